//! Simulation parameters, validated once before a simulation is built.

use crate::domain::Domain;
use crate::kernel::KernelKind;
use crate::material::Material;
use crate::math::{Real, Vec3};
use crate::particles::Layer;

/// How negative pressures from the equation of state are treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NegativePressure {
    /// `p = max(p, 0)`: no tensile forces, the usual choice for free-surface flows (particles at
    /// the surface, which lack neighbours, are not pulled into clumps).
    #[default]
    Clamp,
    /// Keep negative pressures (closed or periodic boxes).
    Keep,
}

/// How density is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum DensityMethod {
    /// Summation over neighbours, eq 4 (the paper's). Density follows the particle
    /// configuration exactly, so a split or merge, which rearranges mass locally, changes the
    /// density (and with `c0 = 10 v_max`, the pressure) of every neighbour at once.
    #[default]
    Summation,
    /// The continuity equation `drho_i/dt = rho_i sum_j V_j (v_i - v_j) . gradW_ij` (Monaghan
    /// 1992, Annu. Rev. Astron. Astrophys. 30:543, eq 2.12 in its `rho_i V_j` form, which holds
    /// at density jumps), integrated by explicit Euler, with the delta-SPH density diffusion
    /// of Molteni & Colagrossi 2009 (Comput. Phys. Commun. 180:861, eq 13) and the linear
    /// hydrostatic correction of Fourtakas et al. 2019 (Comput. Fluids 190:346, eq 14)
    /// weighted by `diffusion` (delta, typically 0.1; 0 = none). Children of a split and a
    /// merged particle carry their density over, so refinement events leave the pressure
    /// field alone: the form adaptive SPH codes use (Vacondio et al. 2013; Chiron et al.
    /// 2018).
    Continuity {
        /// The delta of the density diffusion term (dimensionless, >= 0).
        diffusion: Real,
    },
}

impl DensityMethod {
    /// Continuity with the usual `delta = 0.1`.
    pub const CONTINUITY: Self = Self::Continuity { diffusion: 0.1 };
}

/// Which two-scale form of the pressure and viscosity sums to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TwoScaleForm {
    /// `-sum m_j (p_i/rho_i^2 + p_j/rho_j^2) gradW_ij` and `(mu/rho_i) sum V_j (v_j - v_i)
    /// lapW_ij` with symmetrised kernels: every pair force is antisymmetric, so momentum is
    /// conserved to round-off for any masses. Equals eq 14 when `m_i = m_j`.
    #[default]
    Conservative,
    /// Eqs 14 and 15 as printed, with the pair means `(m_i+m_j)/2` and `(V_i+V_j)/2`. The pair
    /// forces are antisymmetric only when the masses (volumes) of the two particles are equal.
    Paper,
}

/// How boundary particles exert pressure on the fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BoundaryModel {
    /// Adami, Hu & Adams 2012 (J. Comput. Phys. 231:7057, eq 27): each wall particle gets the
    /// pressure extrapolated from its fluid neighbours plus the hydrostatic term
    /// `g . (x_w - x_f) rho_f`, and takes part in the symmetric pressure force (eq 14). Gives
    /// the hydrostatic profile at the wall; the reference of the pysph tank case.
    #[default]
    Adami2012,
    /// Akinci et al. 2012 (ACM TOG 31(4), eq 10): `-rho0 V_b p_i/rho_i^2 gradW`. Energy-
    /// consistent with the wall term in the density, but the fluid must compress near the wall
    /// to carry its weight, so wall pressures run high.
    Akinci2012,
}

/// Time-step control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStepping {
    /// A fixed step (s); the paper uses 0.001 s. Every step checks it against the CFL bound.
    Fixed(Real),
    /// Adaptive: the smallest of the CFL, body-force and viscous limits, at most `max_dt`.
    Adaptive {
        /// CFL number `lambda` in `dt <= lambda s / (c0 + |v|max)`, `s` the smallest spacing.
        cfl: Real,
        /// Upper bound on the step (s).
        max_dt: Real,
    },
}

/// The material of the fluid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidParams {
    /// Rest density `rho0` (kg/m^3).
    pub rest_density: Real,
    /// Numerical speed of sound `c0` (m/s); the Tait stiffness is `B = rho0 c0^2 / 7` (eq 13).
    pub speed_of_sound: Real,
    /// Dynamic viscosity `mu` (Pa s) of eq 15.
    pub viscosity: Real,
    /// Monaghan (1992) artificial viscosity `alpha` (0 = off). Damps the acoustic noise of
    /// weakly compressible SPH; typical 0.01-0.1.
    pub artificial_viscosity: Real,
    /// Treatment of negative pressure.
    pub negative_pressure: NegativePressure,
    /// Background pressure `p_b` (Pa) added to Tait's equation (eq 13) after the clamp:
    /// `p = B ((rho/rho0)^7 - 1) + p_b`. 0 (the default) is eq 13 itself. A positive `p_b`
    /// keeps the pressure positive where the flow's own pressure dips below the reference (a
    /// vortex core), which removes the tensile instability of the symmetric pressure force
    /// (Swegle et al. 1995) that clumps particles there (Morris, Fox & Zhu 1997, J. Comput.
    /// Phys. 136:214, §3; Adami, Hu & Adams 2013, J. Comput. Phys. 241:292, §2.2): the remedy
    /// for closed and periodic flows such as the Taylor–Green vortex
    /// ([`crate::cases::taylor_green`]). Not for free surfaces, where it pushes the surface
    /// particles apart.
    pub background_pressure: Real,
}

impl FluidParams {
    /// Water-like defaults: rho0 = 1000, c0 = 20 m/s, mu = 0, alpha = 0.02, clamped pressure.
    pub fn water() -> Self {
        Self {
            rest_density: 1000.0,
            speed_of_sound: 20.0,
            viscosity: 0.0,
            artificial_viscosity: 0.02,
            negative_pressure: NegativePressure::Clamp,
            background_pressure: 0.0,
        }
    }

    /// Tait stiffness `B = rho0 c0^2 / 7` (Pa).
    pub fn stiffness(&self) -> Real {
        self.rest_density * self.speed_of_sound * self.speed_of_sound / 7.0
    }
}

/// Every parameter of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SimParams {
    /// The simulation box.
    pub domain: Domain,
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// Fluid material; with [`SimParams::materials`], the reference density `rho_ref` of the
    /// lattice masses and the `c0`, artificial viscosity and negative-pressure treatment that
    /// every material shares.
    pub fluid: FluidParams,
    /// The materials of a multi-fluid scene, indexed by the particles' `material` column
    /// (issue #8, [`crate::material`]). Empty (the default): one fluid, `fluid`. Two or more:
    /// the multi-fluid density and pressure of [`crate::multifluid`]. One: the single-fluid
    /// code path, and the material must match `fluid`.
    pub materials: Vec<Material>,
    /// Body acceleration (m/s^2).
    pub gravity: Vec3,
    /// Body forces are ramped in smoothly over this time (s, 0 = applied at once), as the
    /// `tdamp` of pysph's WCSPH scheme: `g(t) = g (sin((t/T - 1/2) pi) + 1) / 2` for `t < T`.
    /// Starting a resting column with full gravity launches an acoustic wave that weakly
    /// compressible SPH damps only slowly.
    pub gravity_ramp: Real,
    /// Lattice spacing of Large particles `s_L` (m); the mass is `rho0 / sum_j W` over that
    /// lattice (about `rho0 s_L^3`, see [`crate::kernel::lattice_sum`]).
    pub spacing: Real,
    /// Support radius over spacing, `h = support_factor * s` (default 2).
    pub support_factor: Real,
    /// Children per split `n` (§4.4, default 3): Small particles have mass `m_L / n` and
    /// support `h_L / cbrt(n)`.
    pub split_count: u32,
    /// Time-step control.
    pub time_stepping: TimeStepping,
    /// Hard CFL bound: a step with `dt (c0 + |v|max) / s` above it fails (default 1).
    pub cfl_limit: Real,
    /// A step in which some particle's density exceeds `rho0 (1 + max_compression)` fails
    /// (default 0.3). Weakly compressible SPH is meant for compressions of about 1 %; 30 % is a
    /// blow-up, not a flow.
    pub max_compression: Real,
    /// Two-scale form of the force sums.
    pub form: TwoScaleForm,
    /// Density by summation (eq 4, default) or by the continuity equation.
    pub density_method: DensityMethod,
    /// Wall pressure model.
    pub boundary_model: BoundaryModel,
    /// Re-sort the particle store by Morton order every this many steps (0 = never); with a
    /// neighbour skin, at every list rebuild.
    pub resort_every: u32,
    /// Verlet skin of the neighbour lists, as a fraction of the smallest support present
    /// (default 0.1; 0 builds the lists every step). Lists of radius `support + skin` are
    /// rebuilt when a particle has moved half the skin and filtered to the exact pairs every
    /// step: fewer candidates tested per step (dam break at 120k, 2 threads, in the collapse:
    /// 90 -> 63 ms per step in session 4) for about 170 more bytes per particle. 0.1 against
    /// 0.2 (session 7, 120k, 2 threads): from rest 33.6-37.3 against 35.7-41.5 ms per step,
    /// in the collapse 50.4 against 51.0 (twice the rebuilds, each filter a third cheaper),
    /// 472 against 568 bytes per fluid particle.
    pub neighbor_skin: Real,
    /// Jacobi sweeps of the zeroth-order pressure-gradient correction at a Large/Small layer
    /// interface ([`crate::interface`]; 0 = off, the default). The correction keeps every pair
    /// force antisymmetric. Single-fluid scenes only.
    pub interface_sweeps: u32,
}

/// Largest [`SimParams::interface_sweeps`].
pub const MAX_INTERFACE_SWEEPS: u32 = 100;

/// An invalid parameter: names the field, the value and what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {allowed}")]
pub struct ParamError {
    /// Path of the field (`fluid.speed_of_sound`).
    pub field: &'static str,
    /// The offending value, printed.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl ParamError {
    pub(crate) fn new(
        field: &'static str,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            field,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

fn positive(field: &'static str, v: Real) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, v, "must be a finite number > 0"))
    }
}

fn non_negative(field: &'static str, v: Real) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(field, v, "must be a finite number >= 0"))
    }
}

impl SimParams {
    /// Defaults for a box `domain` at spacing `spacing`: water, cubic spline, support 2 s,
    /// gravity -9.81 z, adaptive steps with CFL 0.4.
    pub fn new(domain: Domain, spacing: Real) -> Self {
        Self {
            domain,
            kernel: KernelKind::default(),
            fluid: FluidParams::water(),
            materials: Vec::new(),
            gravity: Vec3::new(0.0, 0.0, -9.81),
            gravity_ramp: 0.0,
            spacing,
            support_factor: 2.0,
            split_count: 3,
            time_stepping: TimeStepping::Adaptive {
                cfl: 0.4,
                max_dt: 1e-2,
            },
            cfl_limit: 1.0,
            max_compression: 0.3,
            form: TwoScaleForm::default(),
            density_method: DensityMethod::default(),
            boundary_model: BoundaryModel::default(),
            resort_every: 1,
            neighbor_skin: 0.1,
            interface_sweeps: 0,
        }
    }

    /// Checks every field and relation.
    pub fn validate(&self) -> Result<(), ParamError> {
        let d = &self.domain;
        for k in 0..3 {
            if !(d.min[k].is_finite() && d.max[k].is_finite() && d.max[k] > d.min[k]) {
                return Err(ParamError::new(
                    "domain",
                    format!("min {:?} max {:?}", d.min.to_array(), d.max.to_array()),
                    "min and max must be finite with max > min on every axis",
                ));
            }
        }
        positive("spacing", self.spacing)?;
        positive("support_factor", self.support_factor)?;
        if !(1.0..=5.0).contains(&self.support_factor) {
            return Err(ParamError::new(
                "support_factor",
                self.support_factor,
                "must be in [1, 5]",
            ));
        }
        if !(2..=64).contains(&self.split_count) {
            return Err(ParamError::new(
                "split_count",
                self.split_count,
                "must be an integer in [2, 64]",
            ));
        }
        positive("fluid.rest_density", self.fluid.rest_density)?;
        positive("fluid.speed_of_sound", self.fluid.speed_of_sound)?;
        non_negative("fluid.viscosity", self.fluid.viscosity)?;
        non_negative(
            "fluid.artificial_viscosity",
            self.fluid.artificial_viscosity,
        )?;
        non_negative("fluid.background_pressure", self.fluid.background_pressure)?;
        if !self.gravity.is_finite() {
            return Err(ParamError::new(
                "gravity",
                format!("{:?}", self.gravity.to_array()),
                "must be finite",
            ));
        }
        non_negative("gravity_ramp", self.gravity_ramp)?;
        match self.time_stepping {
            TimeStepping::Fixed(dt) => positive("time.dt", dt)?,
            TimeStepping::Adaptive { cfl, max_dt } => {
                positive("time.cfl", cfl)?;
                if cfl > self.cfl_limit {
                    return Err(ParamError::new(
                        "time.cfl",
                        cfl,
                        format!("must not exceed the CFL limit {}", self.cfl_limit),
                    ));
                }
                positive("time.max_dt", max_dt)?;
            }
        }
        positive("time.cfl_limit", self.cfl_limit)?;
        positive("max_compression", self.max_compression)?;
        if !(0.0..=1.0).contains(&self.neighbor_skin) {
            return Err(ParamError::new(
                "fluid.neighbor_skin",
                self.neighbor_skin,
                "must be in [0, 1] (a fraction of the support; 0 = lists every step)",
            ));
        }
        if self.interface_sweeps > MAX_INTERFACE_SWEEPS {
            return Err(ParamError::new(
                "interface_sweeps",
                self.interface_sweeps,
                format!("must be at most {MAX_INTERFACE_SWEEPS}"),
            ));
        }
        if let DensityMethod::Continuity { diffusion } = self.density_method
            && !(0.0..=1.0).contains(&diffusion)
        {
            return Err(ParamError::new(
                "fluid.density_diffusion",
                diffusion,
                "must be in [0, 1] (delta-SPH uses 0.1)",
            ));
        }
        self.validate_materials()
    }

    fn validate_materials(&self) -> Result<(), ParamError> {
        if self.materials.len() > u16::MAX as usize + 1 {
            return Err(ParamError::new(
                "materials",
                self.materials.len(),
                format!("at most {} materials", u16::MAX as usize + 1),
            ));
        }
        for (k, m) in self.materials.iter().enumerate() {
            let named = |v: Real| format!("{v} (material {k}, \"{}\")", m.name);
            if m.name.trim().is_empty() {
                return Err(ParamError::new(
                    "material.name",
                    format!("\"{}\" (material {k})", m.name),
                    "must not be empty",
                ));
            }
            if let Some(first) = self.materials[..k].iter().position(|o| o.name == m.name) {
                return Err(ParamError::new(
                    "material.name",
                    format!("\"{}\" (material {k})", m.name),
                    format!("must be unique; material {first} has the same name"),
                ));
            }
            for (field, v, strict) in [
                ("material.rest_density", m.rest_density, true),
                ("material.viscosity", m.viscosity, false),
                ("material.surface_tension", m.surface_tension, false),
            ] {
                let ok = v.is_finite() && if strict { v > 0.0 } else { v >= 0.0 };
                if !ok {
                    let allowed = if strict { "> 0" } else { ">= 0" };
                    return Err(ParamError::new(
                        field,
                        named(v),
                        format!("must be a finite number {allowed}"),
                    ));
                }
            }
        }
        if let [m] = self.materials.as_slice()
            && (m.rest_density != self.fluid.rest_density || m.viscosity != self.fluid.viscosity)
        {
            return Err(ParamError::new(
                "material.rest_density",
                format!(
                    "{} kg/m^3, viscosity {} Pa s (the only material, \"{}\")",
                    m.rest_density, m.viscosity, m.name
                ),
                format!(
                    "a one-material scene runs the single-fluid form: must equal fluid.rest_density = {} and fluid.viscosity = {}",
                    self.fluid.rest_density, self.fluid.viscosity
                ),
            ));
        }
        Ok(())
    }

    /// `true` when the scene has two or more materials: density and pressure take the
    /// multi-fluid form of [`crate::multifluid`].
    pub fn multi_fluid(&self) -> bool {
        self.materials.len() > 1
    }

    /// Number of material indices a particle may carry (1 without a material table).
    pub fn material_count(&self) -> usize {
        self.materials.len().max(1)
    }

    /// The fluid parameters of material `k` (rest density and viscosity its own, the rest
    /// shared); `fluid` itself without a material table.
    pub fn material_fluid(&self, k: u16) -> FluidParams {
        match self.materials.get(k as usize) {
            Some(m) if self.multi_fluid() => m.fluid(&self.fluid),
            _ => self.fluid,
        }
    }

    /// Nominal mass of a particle of material `k` in `layer`: the layer mass of
    /// [`SimParams::layers`] scaled by `rho0_k / rho_ref`, so every material fills the same
    /// lattice volume `V_layer` at its own rest density. Single-fluid: exactly the layer mass.
    pub fn particle_mass(&self, k: u16, layer: Layer) -> Real {
        let m = self.layers().mass[layer.index()];
        if self.multi_fluid() {
            m * (self.material_fluid(k).rest_density / self.fluid.rest_density)
        } else {
            m
        }
    }

    /// Body acceleration at time `t`, with the ramp applied.
    pub fn gravity_at(&self, t: Real) -> Vec3 {
        if t >= self.gravity_ramp {
            self.gravity
        } else {
            let s = ((t / self.gravity_ramp - 0.5) * crate::math::PI).sin();
            self.gravity * (0.5 * (s + 1.0))
        }
    }

    /// Per-layer constants.
    pub fn layers(&self) -> LayerParams {
        let c = (self.split_count as Real).cbrt();
        let h = self.support_factor * self.spacing;
        // The same lattice sum holds for both layers: h / s is the same.
        let m = self.fluid.rest_density / self.kernel.lattice_sum(self.spacing, h);
        LayerParams {
            spacing: [self.spacing, self.spacing / c],
            support: [h, h / c],
            mass: [m, m / self.split_count as Real],
        }
    }

    /// The largest stable step by the CFL, body-force and viscous conditions, for the largest
    /// speed `vmax` and acceleration `amax` (Monaghan 1992; Morris et al. 1997).
    pub fn stable_dt(&self, cfl: Real, min_spacing: Real, vmax: Real, amax: Real) -> Real {
        let mut dt = cfl * min_spacing / (self.fluid.speed_of_sound + vmax);
        if amax > 0.0 {
            dt = dt.min(0.25 * (min_spacing / amax).sqrt());
        }
        // The smallest rest density over viscosity among the materials (just `fluid` in a
        // single-fluid scene).
        for k in 0..self.material_count() {
            let f = self.material_fluid(k as u16);
            if f.viscosity > 0.0 {
                dt = dt.min(0.125 * min_spacing * min_spacing * f.rest_density / f.viscosity);
            }
        }
        dt
    }
}

/// Constants of the two layers, computed once from [`SimParams`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerParams {
    /// Lattice spacing per layer (m).
    pub spacing: [Real; 2],
    /// Kernel support radius per layer (m).
    pub support: [Real; 2],
    /// Nominal particle mass per layer (kg).
    pub mass: [Real; 2],
}

impl LayerParams {
    /// Support radius of `layer`.
    #[inline]
    pub fn support_of(&self, layer: Layer) -> Real {
        self.support[layer.index()]
    }

    /// The largest support radius.
    pub fn max_support(&self) -> Real {
        self.support[0].max(self.support[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> SimParams {
        SimParams::new(Domain::new(Vec3::ZERO, Vec3::ONE), 0.01)
    }

    #[test]
    fn defaults_validate() {
        base().validate().unwrap();
    }

    #[test]
    fn errors_name_field_and_value() {
        let mut p = base();
        p.fluid.speed_of_sound = -3.0;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "fluid.speed_of_sound");
        assert!(e.to_string().contains("-3"), "{e}");
        let mut p = base();
        p.spacing = Real::NAN;
        assert_eq!(p.validate().unwrap_err().field, "spacing");
        let mut p = base();
        p.split_count = 1;
        assert_eq!(p.validate().unwrap_err().field, "split_count");
    }

    #[test]
    fn layer_constants_follow_section_4_4() {
        let l = base().layers();
        assert!((l.mass[0] / l.mass[1] - 3.0).abs() < 1e-12);
        assert!((l.support[0].powi(3) / l.support[1].powi(3) - 3.0).abs() < 1e-12);
    }
}
