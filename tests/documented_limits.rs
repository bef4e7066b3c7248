//! The documented bounds are the enforced ones: every constant of `scenario::limits` appears in
//! docs/errors-and-limits-scenarios.md, in a table row that states its value, and the value
//! read from the source is the constant the checks use.

use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `(name, value)` of every `pub const NAME: f64|usize = LITERAL;` of a source file.
fn constants(source: &str) -> Vec<(String, f64)> {
    source
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub const "))
        .map(|rest| {
            let (name, rest) = rest.split_once(':').expect("pub const NAME: T = V;");
            let literal =
                rest.split_once('=').expect("= value").1.trim().trim_end_matches(';').replace('_', "");
            let value: f64 = literal.parse().unwrap_or_else(|_| panic!("{name}: literal `{literal}`"));
            (name.trim().to_owned(), value)
        })
        .collect()
}

/// Every number written in a line of Markdown: `3600`, `0.5`, `1e-6`, `10,000`, `10⁷`, `5·10⁸`.
fn numbers(line: &str) -> Vec<f64> {
    const SUP: [(char, char); 11] = [
        ('⁰', '0'),
        ('¹', '1'),
        ('²', '2'),
        ('³', '3'),
        ('⁴', '4'),
        ('⁵', '5'),
        ('⁶', '6'),
        ('⁷', '7'),
        ('⁸', '8'),
        ('⁹', '9'),
        ('⁻', '-'),
    ];
    // 10⁷ → 1e7, 5·10⁸ → 5e8
    let mut text = String::new();
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        if let Some(&(_, d)) = SUP.iter().find(|(s, _)| *s == c) {
            if text.ends_with("10") {
                text.truncate(text.len() - 2);
                let mantissa = text.ends_with('·');
                if mantissa {
                    text.pop();
                } else {
                    text.push('1');
                }
                text.push('e');
            }
            text.push(d);
        } else if c == ','
            && chars.peek().is_some_and(char::is_ascii_digit)
            && text.ends_with(|p: char| p.is_ascii_digit())
        {
            // thousands separator
        } else {
            text.push(c);
        }
    }
    let text = text.replace('·', " ");
    text.split(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | 'e' | '-')))
        .filter_map(|w| w.trim_matches(|c| c == '.' || c == '-' || c == 'e').parse::<f64>().ok())
        .collect()
}

#[test]
fn every_scenario_limit_is_documented_with_its_value() {
    let source = std::fs::read_to_string(root().join("crates/repro/src/scenario/limits.rs")).unwrap();
    let doc = std::fs::read_to_string(root().join("docs/errors-and-limits-scenarios.md")).unwrap();
    let consts = constants(&source);
    assert!(consts.len() >= 20, "{consts:?}");
    let mut missing = Vec::new();
    for (name, value) in &consts {
        let rows: Vec<&str> =
            doc.lines().filter(|l| l.starts_with('|') && l.contains(&format!("`{name}`"))).collect();
        let stated = rows.iter().any(|r| numbers(r).iter().any(|x| (x - value).abs() <= 1e-12 * value.abs()));
        if !stated {
            missing.push(format!("{name} = {value} (rows: {rows:?})"));
        }
    }
    assert!(missing.is_empty(), "limits not documented with their value:\n{}", missing.join("\n"));
}

#[test]
fn the_parsed_constants_are_the_enforced_ones() {
    use hfic::scenario::limits;
    let source = std::fs::read_to_string(root().join("crates/repro/src/scenario/limits.rs")).unwrap();
    let consts = constants(&source);
    let value = |n: &str| consts.iter().find(|(k, _)| k == n).map(|(_, v)| *v).unwrap();
    assert_eq!(value("MAX_SPEED_FACTOR"), limits::MAX_SPEED_FACTOR);
    assert_eq!(value("MAX_LENGTH"), limits::MAX_LENGTH);
    assert_eq!(value("MAX_SWEEP_POINTS"), limits::MAX_SWEEP_POINTS as f64);
    // and the checks use them: just beyond each bound is refused, at it accepted
    let c = hfic::scenario::Check::new("test");
    assert!(c.speed_factor("s", limits::MAX_SPEED_FACTOR).is_ok());
    assert!(c.speed_factor("s", limits::MAX_SPEED_FACTOR * (1.0 + 1e-15)).is_err());
    assert!(
        c.length("x", -limits::MAX_LENGTH).is_ok() && c.length("x", limits::MAX_LENGTH * 1.000001).is_err()
    );
    assert!(c.force("f", limits::MAX_FORCE).is_ok() && c.force("f", -limits::MAX_FORCE * 1.000001).is_err());
    assert_eq!(numbers("≤ 5·10⁸, 10⁷, 10,000 and 1e-6, (0, 100]"), vec![5e8, 1e7, 10000.0, 1e-6, 0.0, 100.0]);
}
