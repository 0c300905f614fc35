//! The names a panel config (`figures/panels/*.toml`) uses: the continuum
//! theory's closed forms, the error models' paths toward a theory's regime, and
//! the texts of what the forms neglect. Each closed form is the theory module's
//! (docs/model.md, "Analytic results of the paper"); this file only names them.

use super::justify::{self, Path};
use crate::params::Params;
use crate::theory::{MuForm, Theory};
use std::f64::consts::PI;

/// A closed form at parameters `p` and tissue length `l`.
type Form = fn(&Params, f64) -> f64;

/// The closed forms by name, with what each is (for the error message).
pub(crate) const FORMS: &[(&str, &str, Form)] = &[
    (
        "mu_0",
        "pi^2 / (L / sqrt a)^2, main text eq. mu_0",
        |p, l| th(p).mu_0(l / p.cell_area.sqrt()),
    ),
    (
        "mu_0_scale_free",
        "pi^2 a / L^2, scale invariance of surface tensions",
        |p, l| th(p).mu_0(l) * p.cell_area,
    ),
    ("eps_0", "eps_0 = mu_0 / (2 h^2)", |p, l| th(p).eps_0(l)),
    ("eps_c_b", "eps^[B], with the BM", |p, l| th(p).eps_c_b(l)),
    ("eps_buck", "eps_buck^[Delta]", |p, l| th(p).eps_buck(l)),
    ("eps_c_k", "eps^[K], small K", |p, _| th(p).eps_c_k()),
    ("eps_wrink", "eps_wrink^[Delta]", |p, _| th(p).eps_wrink()),
    ("eps_ratio_b", "eps_c / eps_0 = 1 + 4B", |p, _| {
        1.0 + 4.0 * p.bm_rigidity
    }),
    (
        "eps_ratio_delta",
        "eps_c / eps_0 = 1 - Delta^2 / 2",
        |p, _| 1.0 - p.delta * p.delta / 2.0,
    ),
    ("q0_k", "q0^[K] = (2K)^(1/3)", |p, _| th(p).q0_k()),
    ("q0_k_exact", "the SI's exact cubic root", |p, _| {
        th(p).q0_k_exact()
    }),
    ("q0_delta_b", "q0^[Delta,B], first order", |p, _| {
        th(p).q0_delta_b()
    }),
    ("q0_delta_b_exact", "the SI's printed q0_D_B", |p, _| {
        th(p).q0_delta_b_exact()
    }),
    (
        "q0_polynomial",
        "the minimum of the exact root of SI eq. polinom",
        |p, _| q0_of(p, MuForm::Polynomial),
    ),
    (
        "q0_series",
        "the minimum of the series (SI eq. mu_delta_b)",
        |p, _| q0_of(p, MuForm::Series),
    ),
    (
        "q0_ratio",
        "q0^[K,Delta,B] / q0^[K] = 1 + (Delta^2 - 8B) / 6",
        |p, _| 1.0 + (p.delta * p.delta - 8.0 * p.bm_rigidity) / 6.0,
    ),
    ("tau_b", "tau^[B] = 4 pi^4 B / L^4", |p, l| th(p).tau_b(l)),
    ("tau_k", "tau^[K] = 2^(-5/3) K^(4/3)", |p, _| th(p).tau_k()),
    (
        "tau_buck",
        "tau_buck^[Delta] (SI, with the L^-4 term)",
        |p, l| th(p).tau_buck(l),
    ),
    (
        "tau_buck_leading",
        "-pi^2 Delta / L^2, the leading term",
        |p, l| -PI * PI * p.delta / (l * l),
    ),
    ("tau_wrink", "tau_wrink^[Delta], first order", |p, _| {
        th(p).tau_wrink()
    }),
    ("tau_k_delta_b", "tau^[K,Delta,B]", |p, _| {
        th(p).tau_k_delta_b()
    }),
    ("delta_c", "Delta_c = sqrt(2 (1 + 4B))", |p, _| {
        crate::theory::delta_c(p.bm_rigidity)
    }),
    (
        "bm_c",
        "B on the boundary Delta_c: (Delta^2 / 2 - 1) / 4",
        |p, _| (p.delta * p.delta / 2.0 - 1.0) / 4.0,
    ),
    (
        "delta_i",
        "Delta_i = 2^(-1/3) K^(2/3) / (1 - 4B/3)",
        |p, _| th(p).delta_i(),
    ),
    (
        "ring_levy",
        "Levy's 3 D / R^3 of a ring (apical inside), D = B + (2 - Delta^2)/8, R its mid-radius",
        |p, _| {
            crate::theory::ring::levy_pressure(&crate::params::RingParams::new(
                *p,
                crate::params::Apical::Inside,
            ))
        },
    ),
];

fn th(p: &Params) -> Theory {
    Theory::new(p)
}

/// The optimal wavenumber of a form of mu(q) (NaN where there is none).
fn q0_of(p: &Params, form: MuForm) -> f64 {
    th(p).q0(form).ok().flatten().unwrap_or(f64::NAN)
}

/// The closed form called `name`.
pub(crate) fn form(name: &str) -> Option<Form> {
    FORMS.iter().find(|f| f.0 == name).map(|f| f.2)
}

/// The names of the closed forms.
pub(crate) fn form_names() -> String {
    FORMS.iter().map(|f| f.0).collect::<Vec<_>>().join(", ")
}

/// The error models' paths by name (see [`justify`]).
pub(crate) const PATHS: &[&str] = &[
    "longer",
    "longer24",
    "weaker_b",
    "weaker_delta",
    "softer",
    "smaller",
    "closer",
];

/// The path `name` with its neglected terms, the expected order overridden where given.
pub(crate) fn path(name: &str, neglected: &str, order: Option<f64>) -> Option<Path> {
    let p = match name {
        "longer" => justify::longer(neglected),
        "longer24" => justify::longer24(neglected),
        "weaker_b" => justify::weaker_b(neglected),
        "weaker_delta" => justify::weaker_delta(neglected, 1.0),
        "softer" => justify::softer(neglected),
        "smaller" => justify::smaller(neglected),
        "closer" => justify::closer(neglected),
        _ => return None,
    };
    Some(match order {
        Some(order) => Path { order, ..p },
        None => p,
    })
}

/// The neglected terms that several comparisons share, by name; any other text
/// is taken as it is.
pub(crate) fn neglected(text: &str) -> &str {
    match text {
        "buckling" => {
            "the next order of the small-q expansion, relative O(q^2) (q = 2 pi/L = 0.31 at L = 20), \
             and the area compliance, relative O(h / kappa_A) (the theory's cells are incompressible)"
        }
        "buckling4" => {
            "the next orders of the small-q expansion (the SI's form includes a q^2 correction; what \
             it misses is O(q^2), the rest O(q^4), large where q h approaches 1) and the area compliance O(h / kappa_A)"
        }
        "stroma" => {
            "the next order of the small-K expansion, relative O(K^(2/3)), and the area compliance O(1/kappa_A)"
        }
        "wrinkling" => {
            "the next order in |Delta| - Delta_c (the form is first order) and the shift of Delta_c by the \
             area compliance, O(1/kappa_A) against |Delta| - Delta_c"
        }
        "finite_strain" => {
            "the flat state's finite strain (its load is mu = Gamma [(1 - eps)^-2 - 1] = 2 h^2 eps \
             (1 + 3 eps/2 + ...), so mu_c exceeds the linear theory by 3 eps_c / 2, up to 3.3 % here) and the discrete \
             model's O(q^2) corrections; the area compliance does not enter mu_c"
        }
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_are_the_theory_modules_and_names_are_unique() {
        let p = Params {
            delta: 1.6,
            bm_rigidity: 0.1,
            stroma_modulus: 0.01,
            ..Params::new(20)
        };
        let l = p.theory_length();
        let t = Theory::new(&p);
        assert_eq!(form("eps_wrink").unwrap()(&p, l), t.eps_wrink());
        assert_eq!(form("tau_b").unwrap()(&p, 20.0), t.tau_b(20.0));
        assert_eq!(form("delta_c").unwrap()(&p, l), 2.8f64.sqrt());
        // bm_c inverts delta_c
        let q = Params {
            delta: crate::theory::delta_c(0.3),
            ..p
        };
        assert!((form("bm_c").unwrap()(&q, l) - 0.3).abs() < 1e-14);
        let mut names: Vec<&str> = FORMS.iter().map(|f| f.0).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), FORMS.len());
        for n in PATHS {
            assert!(path(n, "x", None).is_some(), "{n}");
        }
        assert!(path("shorter", "x", None).is_none());
    }
}
