//! The checks of a scenario's settings: parameters, materials, expectations, warnings.

use super::*;
use crate::materials::{MaterialId, MaterialTable};
use crate::math::DIM;
use crate::params::{MassModel, Params};

impl Scenario {
    pub(super) fn material(
        &self,
        key: &str,
        table: &MaterialTable,
        name: &str,
    ) -> Result<MaterialId, ScenarioError> {
        table.id(name).ok_or_else(|| {
            self.error(
                key,
                format!(
                    "unknown material `{name}` (known: {})",
                    table.names().join(", ")
                ),
            )
        })
    }

    /// The simulation parameters.
    pub fn params(&self) -> Result<Params, ScenarioError> {
        if self.dim != DIM {
            return Err(self.error(
                "dim",
                format!("this is the {DIM}D build; the scenario is {}D", self.dim),
            ));
        }
        self.positive("dt", self.dt)?;
        self.positive("duration", self.duration)?;
        if self.duration < self.dt {
            return Err(self.error(
                "duration",
                format!(
                    "{} s is shorter than one step (dt = {} s)",
                    self.duration, self.dt
                ),
            ));
        }
        self.positive("output_interval", self.output_interval)?;
        self.finite("gravity", self.gravity)?;
        self.solver.check().map_err(|e| self.invalid("solver", e))?;
        if let Some(settle) = &self.settle {
            settle.check().map_err(|e| self.invalid("settle", e))?;
        }
        if let Some(domain) = &self.domain {
            domain.check().map_err(|e| self.invalid("domain", e))?;
        }
        if self.mass_model == MassModel::Disc && DIM == 3 {
            return Err(self.error("mass_model", "`disc` is a 2D mass model"));
        }
        Ok(Params {
            gravity: self.gravity,
            dt: self.dt,
            solver: self.solver.clone(),
            mass_model: self.mass_model,
            capillary: (self.capillary.check())
                .map(|()| self.capillary.clone())
                .map_err(|e| self.invalid("capillary", e))?,
            measure: (self.measure.check())
                .map(|()| self.measure.clone())
                .map_err(|e| self.invalid("measure", e))?,
            domain: self.domain,
        })
    }

    /// The material table.
    pub fn materials(&self) -> Result<MaterialTable, ScenarioError> {
        self.non_negative("default_friction", self.default_friction)?;
        self.non_negative(
            "default_rolling_resistance",
            self.default_rolling_resistance,
        )?;
        let mut table = MaterialTable::default();
        for (k, m) in self.materials.iter().enumerate() {
            if table.id(&m.name).is_some() {
                return Err(self.error(
                    format!("material[{k}].name"),
                    format!("`{}` is defined twice", m.name),
                ));
            }
            let key = format!("material[{k}].density");
            self.positive(&key, m.density)?;
            if !DENSITIES.contains(&m.density) {
                return Err(self.error(
                    key,
                    format!(
                        "{:e} kg/m^3 is not a material's density (from {:e} to {:e})",
                        m.density,
                        DENSITIES.start(),
                        DENSITIES.end()
                    ),
                ));
            }
            table.add(&m.name, m.density, self.default_friction);
        }
        let n = table.names().len() as MaterialId;
        for a in 0..n {
            for b in a..n {
                table.set_rolling_resistance(a, b, self.default_rolling_resistance);
            }
        }
        for (k, f) in self.friction.iter().enumerate() {
            let key = format!("friction[{k}]");
            let a = self.material(&format!("{key}.between"), &table, &f.between[0])?;
            let b = self.material(&format!("{key}.between"), &table, &f.between[1])?;
            self.non_negative(&format!("{key}.mu"), f.mu)?;
            table.set_friction(a, b, f.mu);
            if let Some(mu_r) = f.mu_r {
                self.non_negative(&format!("{key}.mu_r"), mu_r)?;
                table.set_rolling_resistance(a, b, mu_r);
            }
        }
        Ok(table)
    }

    /// The `[expect]` table checked, as `(name, value, tolerance)`: the `final.*` values in
    /// `summary.json` order, then [`ANGLES_AGREE`] (value 0) when set.
    pub fn expectations(&self) -> Result<Vec<(&'static str, f64, f64)>, ScenarioError> {
        let mut checks = Vec::new();
        for (name, e) in self.expect.values() {
            if !e.value.is_finite() {
                return Err(self.error(
                    format!("expect.{name}.value"),
                    format!("must be finite, not {}", e.value),
                ));
            }
            self.non_negative(&format!("expect.{name}.tol"), e.tol)?;
            checks.push((name, e.value, e.tol));
        }
        if let Some(tol) = self.expect.angles_agree_deg {
            self.non_negative(&format!("expect.{ANGLES_AGREE}"), tol)?;
            checks.push((ANGLES_AGREE, 0.0, tol));
        }
        Ok(checks)
    }

    /// What is legal but unusual in the scenario, each as `key: why`: the run goes on.
    pub fn warnings(&self) -> Vec<String> {
        let mut warnings = Vec::new();
        if self.walls.is_empty() {
            warnings.push("wall: no walls: the grains fall freely".to_owned());
        }
        let frictions = std::iter::once(("default_friction".to_owned(), self.default_friction))
            .chain(
                (self.friction.iter().enumerate())
                    .map(|(k, f)| (format!("friction[{k}].mu"), f.mu)),
            );
        for (key, mu) in frictions {
            if mu > UNUSUAL_FRICTION {
                warnings.push(format!(
                    "{key}: {mu} is an unusual Coulomb coefficient (sand's is 0.3 to 0.8)"
                ));
            }
        }
        warnings
    }
}
