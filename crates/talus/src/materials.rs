//! The material table: a density per material, and a friction and a rolling-resistance
//! coefficient per pair.

/// Index of a material in the [`MaterialTable`].
pub type MaterialId = u16;

/// Materials by name, with the Coulomb friction and the rolling-resistance coefficients of
/// every pair.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MaterialTable {
    names: Vec<String>,
    density: Vec<f64>,
    /// Row-major, symmetric, `len * len`.
    friction: Vec<f64>,
    /// Row-major, symmetric, `len * len`.
    rolling: Vec<f64>,
}

/// The `n * n` row-major `table` grown to `(n + 1) * (n + 1)`, the new row and column `value`.
fn grow(table: &[f64], n: usize, value: f64) -> Vec<f64> {
    let mut grown = vec![value; (n + 1) * (n + 1)];
    for a in 0..n {
        grown[a * (n + 1)..a * (n + 1) + n].copy_from_slice(&table[a * n..(a + 1) * n]);
    }
    grown
}

/// Sets the entries `(a, b)` and `(b, a)` of the `n * n` row-major `table` to `value`.
fn set_pair(table: &mut [f64], n: usize, a: MaterialId, b: MaterialId, value: f64) {
    let (a, b) = (a as usize, b as usize);
    table[a * n + b] = value;
    table[b * n + a] = value;
}

impl MaterialTable {
    /// Adds a material of `density` (kg/m^3; unused for walls) and returns its id. Its friction
    /// with every material is `default_mu` until set with [`MaterialTable::set_friction`], its
    /// rolling resistance 0 until set with [`MaterialTable::set_rolling_resistance`].
    pub fn add(&mut self, name: &str, density: f64, default_mu: f64) -> MaterialId {
        let n = self.names.len();
        self.friction = grow(&self.friction, n, default_mu);
        self.rolling = grow(&self.rolling, n, 0.0);
        self.names.push(name.to_owned());
        self.density.push(density);
        n as MaterialId
    }

    /// Sets the (dimensionless) Coulomb coefficient between materials `a` and `b`.
    pub fn set_friction(&mut self, a: MaterialId, b: MaterialId, mu: f64) {
        set_pair(&mut self.friction, self.names.len(), a, b, mu);
    }

    /// The Coulomb coefficient between materials `a` and `b`.
    #[inline]
    pub fn friction(&self, a: MaterialId, b: MaterialId) -> f64 {
        self.friction[a as usize * self.names.len() + b as usize]
    }

    /// Sets the (dimensionless) rolling-resistance coefficient `mu_r` between materials `a`
    /// and `b`: the rolling moment is bounded by `mu_r r_eff` times the normal impulse.
    pub fn set_rolling_resistance(&mut self, a: MaterialId, b: MaterialId, mu_r: f64) {
        set_pair(&mut self.rolling, self.names.len(), a, b, mu_r);
    }

    /// The rolling-resistance coefficient between materials `a` and `b` (0 unless set).
    #[inline]
    pub fn rolling_resistance(&self, a: MaterialId, b: MaterialId) -> f64 {
        self.rolling[a as usize * self.names.len() + b as usize]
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
