use epiflex::Params;
use epiflex::stability::{optimum, threshold, weakly_nonlinear};
fn main() {
    for gamma in [1.5f64, 2.25, 4.0, 9.0] {
        for b in [0.0, 0.1, 1.0] {
            for k in [0.0, 0.01, 0.1, 1.0] {
                for delta in [-2.5f64, -1.5, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0] {
                    if delta.abs() >= gamma {
                        continue;
                    }
                    let p = Params {
                        gamma,
                        delta,
                        bm_rigidity: b,
                        stroma_modulus: k,
                        ..Params::new(20)
                    };
                    let n = match optimum(&p, None) {
                        Ok(o) => o.n_opt,
                        Err(_) => 20,
                    };
                    let q = Params {
                        n_cells: n.max(6),
                        ..p
                    };
                    let r = threshold(&q, 1, None)
                        .and_then(|t| weakly_nonlinear(&q, &t).map(|w| (t, w)));
                    match r {
                        Ok((t, w)) => {
                            let h2 = gamma;
                            let l = n as f64 / h2.sqrt();
                            let cref = (l / std::f64::consts::PI).powi(2) * 2.0; // scale
                            println!(
                                "G {gamma} D {delta} B {b} K {k} N {n} eps_c {:.3e} c {:.4e} c/ref {:.3} {}",
                                t.eps_c,
                                w.amplitude_slope,
                                w.amplitude_slope / cref,
                                w.bifurcation.as_str()
                            );
                        }
                        Err(e) => println!("G {gamma} D {delta} B {b} K {k} N {n} error {e}"),
                    }
                }
            }
        }
    }
}
