//! The fabric tensor of contact normals, `F = <n (x) n>`, and its anisotropy.

use super::dim::Matrix;
use super::network::force_stats;
use super::{ContactSample, WALL};
use crate::math::{DIM, Vector, height};

/// The fabric of a set of unit normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fabric {
    /// The number of normals.
    pub count: usize,
    /// `F = <n (x) n>`, symmetric with unit trace (dimensionless).
    pub tensor: Matrix,
    /// The eigenvalues of `F`, largest first (dimensionless).
    pub eigenvalues: [f64; DIM],
    /// The principal direction: the unit eigenvector of the largest eigenvalue, its sign chosen
    /// so that it does not point down.
    pub principal: Vector,
    /// The anisotropy `a_c = 2 (F1 - F2)` in 2D, `(5/2) (F1 - F3)` in 3D (dimensionless).
    pub anisotropy: f64,
}

/// The anisotropy of `fabric`, NaN without one (no normal): the observables' value.
pub fn anisotropy_or_nan(fabric: &Option<Fabric>) -> f64 {
    fabric.as_ref().map_or(f64::NAN, |f| f.anisotropy)
}

/// The fabric of `normals` (unit vectors; their signs do not matter); `None` for no normal.
pub fn fabric(normals: impl IntoIterator<Item = Vector>) -> Option<Fabric> {
    let (count, sum) = normals
        .into_iter()
        .fold((0, Matrix::ZERO), |(k, f), n| (k + 1, f + outer(n)));
    if count == 0 {
        return None;
    }
    let tensor = sum * (1.0 / count as f64);
    let (eigenvalues, vectors) = symmetric_eigen(tensor.to_cols_array_2d());
    let principal = vectors[0];
    Some(Fabric {
        count,
        tensor,
        eigenvalues,
        principal: if height(principal) < 0.0 {
            -principal
        } else {
            principal
        },
        // (d + 2) / 2 is the factor of the second-order term of the normals' density in d
        // dimensions: 2 in 2D, 5/2 in 3D.
        anisotropy: (DIM + 2) as f64 / 2.0 * (eigenvalues[0] - eigenvalues[DIM - 1]),
    })
}

/// The fabrics of the force-carrying grain–grain contacts, split by force, and of the bridges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fabrics {
    /// All grain–grain contacts whose normal force exceeds the threshold.
    pub all: Option<Fabric>,
    /// Those whose normal force exceeds their mean.
    pub strong: Option<Fabric>,
    /// The others.
    pub weak: Option<Fabric>,
    /// The grain–grain bridges.
    pub bridges: Option<Fabric>,
}

/// The fabrics of the grain–grain contacts whose normal force exceeds `threshold` (N), strong
/// and weak as in [`force_stats`], and of the grain–grain `bridges`.
pub fn fabrics(
    contacts: &[ContactSample],
    bridges: &[(u32, u32, Vector)],
    threshold: f64,
) -> Fabrics {
    let mean = force_stats(contacts, threshold).map_or(f64::NAN, |s| s.mean);
    let normals = |keep: &dyn Fn(f64) -> bool| {
        fabric(
            contacts
                .iter()
                .filter(|c| c.carries(threshold) && keep(c.normal_force))
                .map(|c| c.normal),
        )
    };
    Fabrics {
        all: normals(&|_| true),
        strong: normals(&|f| f > mean),
        weak: normals(&|f| f <= mean),
        bridges: fabric(bridges.iter().filter(|b| b.1 != WALL).map(|b| b.2)),
    }
}

/// `n (x) n`.
fn outer(n: Vector) -> Matrix {
    Matrix::from_cols_array_2d(&std::array::from_fn(|j| (n * n[j]).to_array()))
}

/// The eigenvalues, largest first, and the unit eigenvectors of a symmetric matrix, by cyclic
/// Jacobi rotations: one algorithm for both dimensions, exact in one rotation in 2D.
fn symmetric_eigen(mut a: [[f64; DIM]; DIM]) -> ([f64; DIM], [Vector; DIM]) {
    let mut v: [[f64; DIM]; DIM] =
        std::array::from_fn(|i| std::array::from_fn(|j| f64::from(i == j)));
    // Jacobi converges quadratically: a few sweeps reach round-off, 16 are ample.
    for _sweep in 0..16 {
        for p in 0..DIM {
            for q in p + 1..DIM {
                if a[p][q] == 0.0 {
                    continue;
                }
                // The rotation in the (p, q) plane that zeroes a[p][q] (Numerical Recipes §11.1).
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + theta.hypot(1.0));
                let c = 1.0 / t.hypot(1.0);
                let s = t * c;
                let rotate = |m: &mut [[f64; DIM]; DIM], k: usize| {
                    let (mp, mq) = (m[k][p], m[k][q]);
                    m[k][p] = c * mp - s * mq;
                    m[k][q] = s * mp + c * mq;
                };
                // A <- J^T A J: J on the columns, then, A being symmetric, on the rows of the
                // transpose; V <- V J.
                for k in 0..DIM {
                    rotate(&mut a, k);
                    rotate(&mut v, k);
                }
                a = transpose(a);
                for k in 0..DIM {
                    rotate(&mut a, k);
                }
                (a[p][q], a[q][p]) = (0.0, 0.0);
            }
        }
    }
    let mut order: [usize; DIM] = std::array::from_fn(|k| k);
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    (
        order.map(|k| a[k][k]),
        order.map(|k| Vector::from_array(std::array::from_fn(|i| v[i][k]))),
    )
}

fn transpose(m: [[f64; DIM]; DIM]) -> [[f64; DIM]; DIM] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::UP;
    use crate::measure::testkit::{contact, lattice};

    /// a_c of normals all along one direction: (d + 2) / 2 times 1.
    const ALIGNED: f64 = if DIM == 2 { 2.0 } else { 2.5 };

    fn axis(k: usize) -> Vector {
        Vector::from_array(std::array::from_fn(|a| f64::from(a == k)))
    }

    #[test]
    fn normals_along_every_axis_are_isotropic() {
        let f = fabric((0..DIM).flat_map(|k| [axis(k), -axis(k)])).unwrap();
        assert_eq!(f.count, 2 * DIM);
        assert_eq!(f.tensor, Matrix::IDENTITY * (1.0 / DIM as f64));
        assert_eq!(f.eigenvalues, [1.0 / DIM as f64; DIM]);
        assert_eq!(f.anisotropy, 0.0);
    }

    #[test]
    fn vertical_normals_are_fully_anisotropic() {
        let f = fabric([UP, -UP, UP]).unwrap();
        assert_eq!(
            f.tensor,
            Matrix::from_cols_array_2d(&std::array::from_fn(|j| (UP * UP[j]).to_array()))
        );
        assert_eq!(f.eigenvalues[0], 1.0);
        assert_eq!(f.principal, UP);
        assert_eq!(f.anisotropy, ALIGNED);
    }

    #[test]
    fn an_oblique_direction_is_found() {
        let n = Vector::ONE.normalize();
        let f = fabric([n, -n]).unwrap();
        assert!(
            (f.eigenvalues[0] - 1.0).abs() < 1e-14
                && f.eigenvalues[1..].iter().all(|e| e.abs() < 1e-14)
        );
        assert!(f.principal.distance(n) < 1e-14, "{}", f.principal);
        assert!((f.anisotropy - ALIGNED).abs() < 1e-14);
    }

    #[test]
    fn eigenpairs_of_a_general_fabric() {
        let normals = lattice(Vector::ONE, &[Vector::ZERO], 3)
            .into_iter()
            .map(|x| (x - Vector::splat(0.8) + UP * 0.3 * x.x).normalize());
        let f = fabric(normals).unwrap();
        let (values, vectors) = symmetric_eigen(f.tensor.to_cols_array_2d());
        assert!((values.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(values.windows(2).all(|w| w[0] >= w[1]));
        for (k, (&l, &v)) in values.iter().zip(&vectors).enumerate() {
            assert!((f.tensor * v - v * l).length() < 1e-14);
            assert!(
                vectors[k + 1..].iter().all(|w| v.dot(*w).abs() < 1e-14)
                    && (v.length() - 1.0).abs() < 1e-14
            );
        }
        assert!(
            values[0] - values[DIM - 1] > 0.1,
            "a test that the set is not isotropic"
        );
    }

    #[test]
    fn strong_weak_and_bridge_fabrics() {
        let x = [Vector::ZERO, UP, Vector::X, -UP];
        let contacts = [
            contact(&x, 0, 1, 3.0),
            contact(&x, 3, 0, 3.0),
            contact(&x, 0, 2, 1.0),
            contact(&x, 2, 0, 1.0),
            ContactSample {
                j: WALL,
                ..contact(&x, 0, 1, 9.0)
            },
        ];
        let bridges = [(0, 2, Vector::X), (1, WALL, UP)];
        let f = fabrics(&contacts, &bridges, 0.0);
        let (strong, weak, bridge) = (f.strong.unwrap(), f.weak.unwrap(), f.bridges.unwrap());
        assert_eq!(
            (strong.count, strong.principal, strong.anisotropy),
            (2, UP, ALIGNED)
        );
        assert_eq!(
            (weak.count, weak.principal, weak.anisotropy),
            (2, Vector::X, ALIGNED)
        );
        assert_eq!(
            (bridge.count, bridge.principal.abs(), bridge.anisotropy),
            (1, Vector::X, ALIGNED)
        );
        // Half vertical, half along x: isotropic in the plane, not in space.
        let all = f.all.unwrap();
        assert_eq!(
            (all.count, all.anisotropy),
            (4, if DIM == 2 { 0.0 } else { 1.25 })
        );
        assert_eq!(fabric([]), None);
    }
}
