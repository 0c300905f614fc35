//! Axis ticks at round steps (1, 2, 5 x 10^k), labelled with exactly the
//! digits the step needs, the same number on every tick of an axis; log axes
//! at decades (or 1-2-5 within a decade or two) with scientific notation
//! outside 1e-3 .. 1e4.

/// One labelled tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    /// Position in axis coordinates (the value, or log10 of it on a log axis).
    pub pos: f64,
    /// The label as printed.
    pub label: String,
}

/// The ticks of one axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Labelled ticks.
    pub major: Vec<Tick>,
    /// Unlabelled minor ticks (axis coordinates), for the light grid.
    pub minor: Vec<f64>,
    /// Labels of a linear axis show value / 10^exponent (the axis label says so).
    pub exponent: Option<i32>,
}

/// Unicode superscript of an integer (DejaVu Sans has the glyphs).
pub fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '\u{207b}',
            '0' => '\u{2070}',
            '1' => '\u{00b9}',
            '2' => '\u{00b2}',
            '3' => '\u{00b3}',
            d => char::from_u32(0x2070 + d.to_digit(10).unwrap_or(0)).unwrap_or(d),
        })
        .collect()
}

/// The decade exponent and 1-2-5 mantissa of a step.
fn decompose(step: f64) -> (i32, f64) {
    let e = (step.log10() + 1e-9).floor() as i32;
    (e, step / 10f64.powi(e))
}

/// The smallest 1-2-5 step not below `raw`.
fn nice_step(raw: f64) -> f64 {
    let e = (raw.log10() + 1e-9).floor();
    let mag = 10f64.powf(e);
    for d in [1.0, 2.0, 5.0, 10.0] {
        if d * mag >= raw * (1.0 - 1e-9) {
            return d * mag;
        }
    }
    10.0 * mag
}

fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let (k0, k1) = (
        (lo / step - 1e-9).ceil() as i64,
        (hi / step + 1e-9).floor() as i64,
    );
    (k0..=k1.max(k0 - 1)).map(|k| k as f64 * step).collect()
}

/// Linear ticks on [lo, hi], at most `max_n` labelled ones (at least two where the
/// range allows).
pub fn linear(lo: f64, hi: f64, max_n: usize) -> Ticks {
    let max_n = max_n.max(2);
    let span = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let mut step = nice_step(span / max_n as f64);
    while multiples(lo, hi, step).len() > max_n {
        step = nice_step(step * 1.01);
    }
    // a very short range may hold one multiple only: halve to the next 1-2-5 step down
    while multiples(lo, hi, step).len() < 2 {
        let (e, d) = decompose(step);
        step = match d.round() as i64 {
            1 => 0.5 * 10f64.powi(e),
            2 => 10f64.powi(e),
            _ => 2.0 * 10f64.powi(e),
        };
    }
    let values = multiples(lo, hi, step);
    let (e_step, d) = decompose(step);
    let biggest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let exponent = if biggest >= 1e5 || (biggest > 0.0 && biggest < 1e-3) {
        Some((biggest.log10() + 1e-9).floor() as i32)
    } else {
        None
    };
    let shift = exponent.unwrap_or(0);
    let decimals = (shift - e_step).max(0) as usize;
    let major = values
        .iter()
        .map(|&v| {
            let v = if v.abs() < 1e-6 * step { 0.0 } else { v };
            let shown = v / 10f64.powi(shift);
            let mut label = format!("{shown:.decimals$}");
            if label.starts_with('-') && label[1..].chars().all(|c| c == '0' || c == '.') {
                label.remove(0);
            }
            Tick { pos: v, label }
        })
        .collect();
    let sub = if (d - 2.0).abs() < 1e-6 { 4.0 } else { 5.0 };
    let minor = multiples(lo, hi, step / sub)
        .into_iter()
        .filter(|m| values.iter().all(|v| (v - m).abs() > 1e-6 * step))
        .collect();
    Ticks {
        major,
        minor,
        exponent,
    }
}

/// A positive value m 10^e, printed plainly in 1e-3 .. 1e4 and as m x 10^e outside.
fn log_label(v: f64, plain: bool) -> String {
    let e = (v.log10() + 1e-9).floor() as i32;
    let m = (v / 10f64.powi(e)).round() as i64;
    if plain {
        format!("{v:.*}", (-e).max(0) as usize)
    } else if m == 1 {
        format!("10{}", superscript(e))
    } else {
        format!("{m}\u{00d7}10{}", superscript(e))
    }
}

/// Ticks of a log axis spanning log10 values [lo, hi].
pub fn log(lo: f64, hi: f64, max_n: usize) -> Ticks {
    let max_n = max_n.max(2);
    let decades: Vec<i32> = ((lo - 1e-9).ceil() as i32..=(hi + 1e-9).floor() as i32).collect();
    let in_range = |p: f64| p >= lo - 1e-9 && p <= hi + 1e-9;
    let mut values: Vec<f64> = Vec::new();
    let mut minor: Vec<f64> = Vec::new();
    if decades.len() >= 3 {
        let every = decades.len().div_ceil(max_n).max(1);
        for (i, &d) in decades.iter().enumerate() {
            if i % every == 0 {
                values.push(10f64.powi(d));
            }
        }
        if every == 1 {
            for d in decades[0] - 1..=decades[decades.len() - 1] {
                for j in 2..10 {
                    let p = (j as f64).log10() + d as f64;
                    if in_range(p) {
                        minor.push(p);
                    }
                }
            }
        }
    } else {
        let (d0, d1) = ((lo - 1e-9).floor() as i32, (hi + 1e-9).ceil() as i32);
        for set in [&[1.0, 2.0, 5.0][..], &[1.0, 3.0][..], &[1.0][..]] {
            values.clear();
            for d in d0..=d1 {
                for m in set {
                    let v = m * 10f64.powi(d);
                    if in_range(v.log10()) {
                        values.push(v);
                    }
                }
            }
            if values.len() <= max_n {
                break;
            }
        }
        if values.len() < 2 {
            // less than a decade: round steps in the values themselves
            let t = linear(10f64.powf(lo), 10f64.powf(hi), max_n);
            return Ticks {
                major: t
                    .major
                    .into_iter()
                    .filter(|k| k.pos > 0.0)
                    .map(|k| Tick {
                        pos: k.pos.log10(),
                        label: k.label,
                    })
                    .collect(),
                minor: t
                    .minor
                    .into_iter()
                    .filter(|&m| m > 0.0)
                    .map(f64::log10)
                    .collect(),
                exponent: t.exponent,
            };
        }
        for d in d0..=d1 {
            for j in 1..10 {
                let v = j as f64 * 10f64.powi(d);
                let p = v.log10();
                if in_range(p) && values.iter().all(|u| (u / v - 1.0).abs() > 1e-9) {
                    minor.push(p);
                }
            }
        }
    }
    let plain = values
        .iter()
        .all(|&v| (1e-3 * (1.0 - 1e-9)..1e4).contains(&v));
    Ticks {
        major: values
            .iter()
            .map(|&v| Tick {
                pos: v.log10(),
                label: log_label(v, plain),
            })
            .collect(),
        minor,
        exponent: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn labels(t: &Ticks) -> Vec<&str> {
        t.major.iter().map(|k| k.label.as_str()).collect()
    }

    #[test]
    fn the_ticks_of_the_issue_are_exact() {
        // 4a: tau from 0 to 0.003; labels 0.0015 and 0.0020 must differ
        let t = linear(-0.0001, 0.0031, 8);
        assert_eq!(
            labels(&t),
            [
                "0.0000", "0.0005", "0.0010", "0.0015", "0.0020", "0.0025", "0.0030"
            ]
        );
        // decimals follow the step, the same on every tick
        let t = linear(-0.05, 1.05, 6);
        assert_eq!(labels(&t), ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let t = linear(0.8, 5.2, 8);
        assert_eq!(labels(&t), ["1", "2", "3", "4", "5"]);
        let t = linear(-1.3, 1.3, 7);
        assert_eq!(labels(&t), ["-1.0", "-0.5", "0.0", "0.5", "1.0"]);
        // tiny values get a common exponent
        let t = linear(0.0, 4.2e-5, 6);
        assert_eq!(t.exponent, Some(-5));
        assert_eq!(labels(&t), ["0", "1", "2", "3", "4"]);
    }

    #[test]
    fn log_axes_use_decades_or_1_2_5() {
        let t = log(-4.2, -0.9, 8);
        assert_eq!(
            labels(&t),
            [
                "10\u{207b}\u{2074}",
                "10\u{207b}\u{00b3}",
                "10\u{207b}\u{00b2}",
                "10\u{207b}\u{00b9}"
            ]
        );
        let t = log(0.1, 0.52, 8); // 1.26 .. 3.3: one 1-2-5 value only, so round linear steps
        assert_eq!(labels(&t), ["1.5", "2.0", "2.5", "3.0"]);
        let t = log(-2.1, -0.3, 8); // 0.008 .. 0.5
        assert_eq!(labels(&t), ["0.01", "0.02", "0.05", "0.1", "0.2", "0.5"]);
        let t = log(0.2, 0.45, 6); // 1.58 .. 2.8: inside one decade, linear steps
        assert!(t.major.len() >= 2, "{t:?}");
    }

    fn parse(label: &str, exponent: Option<i32>) -> f64 {
        label.parse::<f64>().unwrap() * 10f64.powi(exponent.unwrap_or(0))
    }

    proptest! {
        #[test]
        fn linear_labels_are_distinct_round_and_exact(
            lo in -1e3f64..1e3, span_exp in -5.0f64..6.0, n in 3usize..10
        ) {
            let hi = lo + 10f64.powf(span_exp);
            let t = linear(lo, hi, n);
            // a range holding fewer than two multiples of the step takes the next step down,
            // at most 2.5 times as many ticks
            prop_assert!(t.major.len() >= 2 && t.major.len() as f64 <= 2.5 * n as f64 + 1.0, "{:?}", t);
            let ls = labels(&t);
            let digits: Vec<usize> = ls.iter().map(|l| l.split('.').nth(1).map_or(0, str::len)).collect();
            prop_assert!(digits.iter().all(|&d| d == digits[0]), "{:?}", ls);
            for w in ls.windows(2) { prop_assert_ne!(w[0], w[1]); }
            let step = t.major[1].pos - t.major[0].pos;
            for k in &t.major {
                let v = parse(&k.label, t.exponent);
                let tol = (1e-6 * step).max(1e-12 * k.pos.abs());
                prop_assert!((v - k.pos).abs() <= tol, "{} vs {}", k.label, k.pos);
                prop_assert!(k.pos >= lo - 1e-9 * step && k.pos <= hi + 1e-9 * step);
            }
            let d = step / 10f64.powf((step.log10() + 1e-6).floor());
            prop_assert!([1.0, 2.0, 5.0].iter().any(|m| (d - m).abs() < 1e-4), "step {}", step);
        }
    }
}
