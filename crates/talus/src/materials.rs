//! The material table: a density per material and a friction coefficient per pair.

/// Index of a material in the [`MaterialTable`].
pub type MaterialId = u16;

/// Materials by name, with the Coulomb friction coefficient of every pair.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialTable {
    names: Vec<String>,
    density: Vec<f64>,
    /// Row-major, symmetric, `len * len`.
    friction: Vec<f64>,
}

impl MaterialTable {
    /// Adds a material of `density` (kg/m^3; unused for walls) and returns its id. Its friction
    /// with every material is `default_mu` until set with [`MaterialTable::set_friction`].
    pub fn add(&mut self, name: &str, density: f64, default_mu: f64) -> MaterialId {
        let n = self.names.len();
        let mut friction = vec![default_mu; (n + 1) * (n + 1)];
        for a in 0..n {
            for b in 0..n {
                friction[a * (n + 1) + b] = self.friction[a * n + b];
            }
        }
        self.friction = friction;
        self.names.push(name.to_owned());
        self.density.push(density);
        n as MaterialId
    }

    /// Sets the (dimensionless) Coulomb coefficient between materials `a` and `b`.
    pub fn set_friction(&mut self, a: MaterialId, b: MaterialId, mu: f64) {
        let n = self.names.len();
        let (a, b) = (a as usize, b as usize);
        self.friction[a * n + b] = mu;
        self.friction[b * n + a] = mu;
    }

    /// The Coulomb coefficient between materials `a` and `b`.
    #[inline]
    pub fn friction(&self, a: MaterialId, b: MaterialId) -> f64 {
        self.friction[a as usize * self.names.len() + b as usize]
    }

    /// The density (kg/m^3) of material `m`.
    pub fn density(&self, m: MaterialId) -> f64 {
        self.density[m as usize]
    }

    /// The id of the material called `name`.
    pub fn id(&self, name: &str) -> Option<MaterialId> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| i as MaterialId)
    }

    /// The names of the materials, in id order.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}
