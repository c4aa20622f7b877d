//! Numbers as both apps print them: the timing overlay, the benchmark tables and the method
//! line. One place, so an Android and an iPhone screenshot of the same run read the same.
//!
//! "–" stands for a missing or non-finite number. Digit groups are separated by a space
//! ("12 345"): it reads the same in every locale, unlike "," or ".". Exponents are written as
//! C's printf does ("2.99e-04"), which both apps printed before.

use crate::{Integrator, MethodChoice, MethodGoal};

/// What a missing number prints as.
pub const NONE: &str = "–";

fn finite(v: Option<f64>) -> Option<f64> {
    v.filter(|x| x.is_finite())
}

/// `value` with `digits` mantissa decimals and a signed two-digit exponent: "2.99e-04".
pub fn exponent(value: f64, digits: usize) -> String {
    let s = format!("{value:.digits$e}");
    match s.split_once('e') {
        Some((mantissa, exp)) => {
            let (sign, digits) = exp.strip_prefix('-').map_or(("+", exp), |d| ("-", d));
            format!("{mantissa}e{sign}{digits:0>2}")
        }
        None => s,
    }
}

/// The digits of an integer string in groups of three: "2094002" -> "2 094 002".
fn group(integer: &str) -> String {
    let (sign, digits) = integer.strip_prefix('-').map_or(("", integer), |d| ("-", d));
    let mut out = String::with_capacity(digits.len() + digits.len() / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(' ');
        }
        out.push(c);
    }
    format!("{sign}{out}")
}

/// The overlay's ms: three significant figures where they fit (0.0123, 0.500, 1.23, 12.3, 123).
#[uniffi::export]
pub fn format_ms(value: Option<f64>) -> String {
    match finite(value) {
        None => NONE.into(),
        Some(v) if v < 0.1 => format!("{v:.4}"),
        Some(v) if v < 1.0 => format!("{v:.3}"),
        Some(v) if v < 10.0 => format!("{v:.2}"),
        Some(v) if v < 100.0 => format!("{v:.1}"),
        Some(v) => format!("{v:.0}"),
    }
}

/// ms as the benchmark tables print them (`hooke paper`'s precision): 2733, 19.48, 0.0137.
#[uniffi::export]
pub fn format_table_ms(value: Option<f64>) -> String {
    match finite(value) {
        None => NONE.into(),
        Some(v) if v >= 100.0 => format!("{v:.0}"),
        Some(v) if v >= 1.0 => format!("{v:.2}"),
        Some(v) => format!("{v:.4}"),
    }
}

/// A rate (steps/s, FPS): one decimal below 10 ("9.5"), else a grouped integer ("12 345").
#[uniffi::export]
pub fn format_rate(value: Option<f64>) -> String {
    match finite(value) {
        None => NONE.into(),
        Some(v) if v.abs() < 10.0 => format!("{v:.1}"),
        Some(v) => group(&format!("{v:.0}")),
    }
}

/// A count in groups of three: "2 094 002".
#[uniffi::export]
pub fn format_count(value: i64) -> String {
    group(&value.to_string())
}

/// How many times faster ours is than the paper's: "12×" from 10, "1.5×" below; "–" for none
/// or a non-positive ratio.
#[uniffi::export]
pub fn format_speedup(value: Option<f64>) -> String {
    match finite(value) {
        Some(v) if v >= 10.0 => format!("{v:.0}×"),
        Some(v) if v > 0.0 => format!("{v:.1}×"),
        _ => NONE.into(),
    }
}

/// Simulated seconds per second of stepping: "0.97x real time", "14x real time".
#[uniffi::export]
pub fn format_realtime(factor: Option<f64>) -> String {
    match finite(factor) {
        None => format!("{NONE} real time"),
        Some(f) if f < 10.0 => format!("{f:.2}x real time"),
        Some(f) => format!("{f:.0}x real time"),
    }
}

/// A length in metres as cm, mm or m, whichever reads best: "3.7 cm", "0.42 mm", "2.0e-06 m".
#[uniffi::export]
pub fn format_length(metres: f64) -> String {
    match metres {
        m if !m.is_finite() => NONE.into(),
        m if m >= 0.01 => format!("{:.1} cm", m * 100.0),
        m if m >= 1e-4 => format!("{:.2} mm", m * 1000.0),
        m => format!("{} m", exponent(m, 1)),
    }
}

/// Seconds (a time step, a time): 3 decimals from 0.1 s ("0.250 s"), else three significant
/// digits with an exponent ("1.50e-04 s").
#[uniffi::export]
pub fn format_seconds(value: f64) -> String {
    match value {
        v if !v.is_finite() => format!("{NONE} s"),
        v if v.abs() >= 0.1 || v == 0.0 => format!("{v:.3} s"),
        v => format!("{} s", exponent(v, 2)),
    }
}

/// A method as the pickers name it: "euler", "projective bdf2 multigrid x8" (defaults left out).
#[uniffi::export]
pub fn format_method(choice: MethodChoice) -> String {
    if choice.integrator != Integrator::Projective {
        return choice.integrator.name().into();
    }
    let mut parts = vec!["projective".to_string()];
    parts.extend(choice.scheme.map(|s| hooke::Scheme::from(s).name().to_string()));
    parts.extend(choice.global_solve.map(|s| hooke::GlobalSolve::from(s).name().to_string()));
    parts.extend(choice.iterations.map(|i| format!("x{i}")));
    parts.join(" ")
}

/// The applied method and its published error, e.g. "real time: projective bdf2 x8 · RMS error
/// 5.0 cm at 1 s (1.60x real time on pixel 8)", with the size it was measured at when that is
/// not the scene's, and a note when the table had no method meeting the goal.
#[uniffi::export]
pub fn format_published(choice: MethodChoice, goal: MethodGoal) -> String {
    let goal = match goal {
        MethodGoal::Accurate => "accurate",
        MethodGoal::RealTime => "real time",
    };
    let at = match choice.t_end {
        Some(t) if t == t.round() => format!(" at {t:.0} s"),
        Some(t) => format!(" at {t:.2} s"),
        None => String::new(),
    };
    let machine = choice.machine.as_ref().map(|m| format!(" on {m}")).unwrap_or_default();
    let size = if choice.exact_size { String::new() } else { format!(" · measured at {}", choice.resolution) };
    let unmet = if choice.goal_met { "" } else { " · none met the goal" };
    format!(
        "{goal}: {} · RMS error {}{at} ({}{machine}){size}{unmet}",
        format_method(choice.clone()),
        format_length(choice.rms_error_m),
        format_realtime(Some(choice.realtime_factor)),
    )
}

/// The golden vectors: inputs and the outputs every language must give for them (this crate's
/// tests and both app cores' tests assert the same table; the app tests cannot read the repo,
/// so the library hands it to them).
pub const GOLDEN: &str = include_str!("../golden/app-core.tsv");

/// [`GOLDEN`]: tab-separated `kind input expected` lines, `#` comments.
#[uniffi::export]
pub fn app_core_golden_vectors() -> String {
    GOLDEN.into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timing::summarize;

    fn input(s: &str) -> Option<f64> {
        match s {
            "none" => None,
            "nan" => Some(f64::NAN),
            s => Some(s.parse().unwrap()),
        }
    }

    /// Every line of the golden table, run through this crate's functions.
    #[test]
    fn golden_vectors() {
        let mut checked = 0;
        for line in GOLDEN.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#')) {
            let cols: Vec<&str> = line.split('\t').collect();
            assert_eq!(cols.len(), 3, "{line:?}");
            let (kind, inp, want) = (cols[0], cols[1], cols[2]);
            let got = match kind {
                "ms" => format_ms(input(inp)),
                "table_ms" => format_table_ms(input(inp)),
                "rate" => format_rate(input(inp)),
                "count" => format_count(inp.parse().unwrap()),
                "speedup" => format_speedup(input(inp)),
                "realtime" => format_realtime(input(inp)),
                "length" => format_length(inp.parse().unwrap()),
                "seconds" => format_seconds(inp.parse().unwrap()),
                "summary" | "summary_ms" => {
                    let v: Vec<f64> = inp.split(' ').map(|x| x.parse().unwrap()).collect();
                    let s = summarize(&v).unwrap();
                    if kind == "summary" {
                        let want: Vec<f64> = want.split(' ').map(|x| x.parse().unwrap()).collect();
                        let got = [f64::from(s.count), s.mean, s.min, s.max, s.p50, s.p95];
                        assert!(got.iter().zip(&want).all(|(g, w)| (g - w).abs() <= 1e-12 * w.abs()), "{inp}: {got:?}");
                        want.len().to_string()
                    } else {
                        format!("mean {} p95 {}", format_ms(Some(s.mean)), format_ms(Some(s.p95)))
                    }
                }
                other => panic!("unknown kind {other}"),
            };
            if kind != "summary" {
                assert_eq!(got, want, "{kind} {inp}");
            }
            checked += 1;
        }
        assert!(checked >= 40, "only {checked} golden vectors");
    }

    #[test]
    fn exponents_are_written_as_printf_does() {
        assert_eq!(exponent(2.99e-4, 2), "2.99e-04");
        assert_eq!(exponent(1.5e12, 1), "1.5e+12");
        assert_eq!(exponent(-3e-100, 0), "-3e-100");
    }
}
