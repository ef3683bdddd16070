//! Morton (Z-order) codes of integer cell coordinates.

/// Spreads the low 21 bits of `v` so that bit `k` lands at bit `3k`.
#[inline]
fn spread(v: u32) -> u64 {
    let mut x = (v as u64) & 0x1f_ffff;
    x = (x | (x << 32)) & 0x001f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x001f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    x = (x | (x << 2)) & 0x1249_2492_4924_9249;
    x
}

/// Interleaves three 21-bit cell coordinates into one 63-bit Morton code.
#[inline]
pub fn encode(c: [u32; 3]) -> u64 {
    spread(c[0]) | (spread(c[1]) << 1) | (spread(c[2]) << 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(c: [u32; 3]) -> u64 {
        let mut k = 0u64;
        for b in 0..21 {
            for (a, v) in c.iter().enumerate() {
                k |= (((v >> b) & 1) as u64) << (3 * b + a);
            }
        }
        k
    }

    #[test]
    fn matches_bitwise_definition() {
        for c in [
            [0, 0, 0],
            [1, 0, 0],
            [0, 1, 0],
            [0, 0, 1],
            [5, 9, 3],
            [0x1f_ffff, 7, 0x12345],
        ] {
            assert_eq!(encode(c), naive(c), "{c:?}");
        }
    }
}
