//! The grounds the benchmarks run on besides the paper's viscous one (`mod grounds;` in each
//! benchmark target): the Coulomb and directional grounds of `python -m snakepf_rs compare`.

use snakepf::{Coulomb, Directional, Ground, GroundLaw};

/// `(name, ground)`: smoothed Coulomb and directional Coulomb friction.
pub(crate) fn other_grounds() -> [(&'static str, Ground); 2] {
    [
        (
            "coulomb",
            Ground {
                law: GroundLaw::Coulomb(Coulomb {
                    mu_t: 0.02,
                    mu_n: 0.2,
                    smoothing: 0.01,
                }),
                gravity: 9.81,
            },
        ),
        (
            "directional",
            Ground {
                law: GroundLaw::Directional(Directional {
                    mu_forward: 0.01,
                    mu_backward: 0.05,
                    mu_normal: 0.2,
                    smoothing: 0.01,
                }),
                gravity: 9.81,
            },
        ),
    ]
}
