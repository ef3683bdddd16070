//! Reference tables: `#` comment lines, one header row of column names, then rows of numbers.

use crate::Real;

/// A parsed reference table.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column names, from the header row.
    pub header: Vec<String>,
    /// Rows of numbers, one value per column. A cell that is not a number is `NaN`.
    pub rows: Vec<Vec<Real>>,
}

/// Why a table could not be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    /// The text has no header row.
    #[error("reference table: no header row (allowed: '#' comments, a header, rows of numbers)")]
    NoHeader,
    /// A row has another number of cells than the header.
    #[error("reference table: data row {row} has {cells} cells, the header has {columns}")]
    Ragged {
        /// Row number among the data rows, from 1.
        row: usize,
        /// Cells in that row.
        cells: usize,
        /// Columns of the header.
        columns: usize,
    },
    /// No column of that name.
    #[error("reference table: no column '{name}' (columns: {columns})")]
    NoColumn {
        /// The name asked for.
        name: String,
        /// The header, comma-separated.
        columns: String,
    },
}

impl Table {
    /// Parses the text of a reference CSV.
    pub fn parse(text: &str) -> Result<Self, TableError> {
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or(TableError::NoHeader)?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut rows = Vec::new();
        for (k, l) in lines.enumerate() {
            let row: Vec<Real> = l
                .split(',')
                .map(|v| v.trim().parse::<Real>().unwrap_or(Real::NAN))
                .collect();
            if row.len() != header.len() {
                return Err(TableError::Ragged {
                    row: k + 1,
                    cells: row.len(),
                    columns: header.len(),
                });
            }
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    /// The values of the column `name`.
    pub fn column(&self, name: &str) -> Result<Vec<Real>, TableError> {
        let k = self
            .header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| TableError::NoColumn {
                name: name.to_string(),
                columns: self.header.join(","),
            })?;
        Ok(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// Linear interpolation in a table sorted by `x`, constant beyond its ends.
pub fn interp(xs: &[Real], ys: &[Real], x: Real) -> Real {
    if x <= xs[0] {
        return ys[0];
    }
    for k in 1..xs.len() {
        if x <= xs[k] {
            let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
            return ys[k - 1] + t * (ys[k] - ys[k - 1]);
        }
    }
    *ys.last().unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_comments_header_and_rows() {
        let t = Table::parse("# c\nT,Z\n0.5, 1.0\n1,2\n").unwrap();
        assert_eq!(t.header, ["T", "Z"]);
        assert_eq!(t.column("Z").unwrap(), [1.0, 2.0]);
        assert!(matches!(t.column("x"), Err(TableError::NoColumn { .. })));
        assert_eq!(
            Table::parse("T,Z\n1\n"),
            Err(TableError::Ragged {
                row: 1,
                cells: 1,
                columns: 2
            })
        );
        assert_eq!(Table::parse("# only\n"), Err(TableError::NoHeader));
        assert_eq!(interp(&[0.0, 1.0], &[0.0, 2.0], 0.25), 0.5);
        assert_eq!(interp(&[0.0, 1.0], &[0.0, 2.0], 5.0), 2.0);
    }
}
