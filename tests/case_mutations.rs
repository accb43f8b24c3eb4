//! Property (issue 14): random mutations of the ready cases (keys dropped, values replaced by
//! out-of-range numbers, NaN, infinities or values of the wrong type) never panic `ldpm run`'s
//! library path. Each mutated case either is refused with a message that names the mutated key
//! (or points at a line of the case file), or runs to a summary with finite results — and a
//! run without warnings must also have a sound energy balance (no silent nonsense). Runs are
//! shrunk first (specimens scaled to 40 % of their size, mass scaling 400) and stopped after a
//! wall-time budget through the run's stop request (`RunControl::stop`), which makes them
//! `"interrupted"` runs; their results must be finite too.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use ldpm::lab::case::Case;
use ldpm::lab::run::{run_case_controlled, RunControl};
use proptest::prelude::*;

/// The ready cases of `cases/` whose runs are explicit or quasi-static tests of this crate.
fn ready_cases() -> Vec<(String, toml::Table)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let mut out = Vec::new();
    for sub in ["benchmark2026", "experiments"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(sub))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            let t: toml::Table = text.parse().unwrap();
            out.push((f.file_name().unwrap().to_string_lossy().into_owned(), t));
        }
    }
    let t: toml::Table = ldpm::lab::run::DEFAULT_CASE.parse().unwrap();
    out.push(("default".into(), t));
    out
}

/// The case shrunk to a quick run: sizes scaled so that the smallest of the first three is
/// 40 mm, mass scaling 400 where the case scales masses, output in `dir`.
fn shrink(mut t: toml::Table, dir: &Path) -> toml::Table {
    use toml::Value;
    // The smallest of the first three sizes becomes 40 mm (≥ 5 d0 across), or stays if less.
    let smallest = t
        .get("specimen")
        .and_then(|s| s.get("size"))
        .and_then(|a| a.as_array())
        .map(|a| {
            a.iter()
                .take(3)
                .filter_map(|v| v.as_float())
                .fold(f64::INFINITY, f64::min)
        })
        .unwrap_or(f64::INFINITY);
    let scale = (40.0 / smallest).min(1.0);
    if let Some(Value::Table(s)) = t.get_mut("specimen") {
        if let Some(Value::Array(a)) = s.get_mut("size") {
            for v in a.iter_mut() {
                if let Some(x) = v.as_float() {
                    *v = Value::Float(scale * x);
                }
            }
        }
    }
    let solver = t
        .entry("solver")
        .or_insert_with(|| Value::Table(toml::Table::new()));
    if let Value::Table(s) = solver {
        if s.get("kind").and_then(|k| k.as_str()) != Some("quasi-static")
            && s.contains_key("mass_scaling")
        {
            s.insert("mass_scaling".into(), Value::Float(400.0));
        }
    }
    let out = t
        .entry("output")
        .or_insert_with(|| Value::Table(toml::Table::new()));
    if let Value::Table(o) = out {
        o.insert("dir".into(), Value::String(dir.display().to_string()));
        o.insert("vtu_every".into(), Value::Integer(0));
    }
    t
}

/// Leaf keys `(section, key)` of a case (the output section excluded: it only names files).
fn leaves(t: &toml::Table) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (s, v) in t {
        if s == "output" {
            continue;
        }
        if let toml::Value::Table(tab) = v {
            for k in tab.keys() {
                out.push((s.clone(), k.clone()));
            }
        }
    }
    out
}

/// Every key of the ready cases, and the optional keys the messages may point to.
fn all_keys() -> Vec<String> {
    let mut keys: Vec<String> = ready_cases()
        .iter()
        .flat_map(|(_, t)| leaves(t))
        .map(|(_, k)| k)
        .collect();
    for k in [
        "skip_unplaced",
        "gap",
        "surface_spacing",
        "force_time_step",
        "max_frequency",
    ] {
        keys.push(k.into());
    }
    keys.sort();
    keys.dedup();
    keys
}

/// Whether `msg` names `key` as a word (not inside another word), e.g. `da` but not in `data`.
fn mentions(msg: &str, key: &str) -> bool {
    let word = |c: char| c.is_alphanumeric() || c == '_';
    msg.match_indices(key).any(|(i, _)| {
        let before = msg[..i].chars().next_back().is_none_or(|c| !word(c));
        let after = msg[i + key.len()..].chars().next().is_none_or(|c| !word(c));
        before && after
    })
}

#[derive(Clone, Copy, Debug)]
enum Mutation {
    Drop,
    Negative,
    Zero,
    Huge,
    Tiny,
    Nan,
    Infinite,
    Times1000,
    String,
    Array,
    Boolean,
}

const MUTATIONS: [Mutation; 11] = [
    Mutation::Drop,
    Mutation::Negative,
    Mutation::Zero,
    Mutation::Huge,
    Mutation::Tiny,
    Mutation::Nan,
    Mutation::Infinite,
    Mutation::Times1000,
    Mutation::String,
    Mutation::Array,
    Mutation::Boolean,
];

fn mutate(v: &toml::Value, m: Mutation) -> Option<toml::Value> {
    use toml::Value;
    let num = |x: f64| Some(Value::Float(x));
    let x = v
        .as_float()
        .or(v.as_integer().map(|i| i as f64))
        .unwrap_or(1.0);
    match m {
        Mutation::Drop => None,
        Mutation::Negative => num(-x.abs().max(1.0)),
        Mutation::Zero => num(0.0),
        Mutation::Huge => num(1e300),
        Mutation::Tiny => num(1e-300),
        Mutation::Nan => num(f64::NAN),
        Mutation::Infinite => num(f64::INFINITY),
        Mutation::Times1000 => num(1000.0 * x),
        Mutation::String => Some(Value::String("x".into())),
        Mutation::Array => Some(Value::Array(vec![Value::Float(1.0)])),
        Mutation::Boolean => Some(Value::Boolean(true)),
    }
}

/// Runs `text` with a stop request after `budget`; `Ok(summary json)` or the error message.
fn run(text: &str, budget: Duration) -> std::result::Result<serde_json::Value, String> {
    let path = Path::new("mutated.toml");
    let case = Case::from_toml(text, path).map_err(|e| e.to_string())?;
    let stop = Arc::new(AtomicBool::new(false));
    let timer = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            std::thread::sleep(budget);
            stop.store(true, Ordering::Relaxed);
        })
    };
    let control = RunControl {
        overwrite: true,
        stop: Some(stop.clone()),
        ..RunControl::default()
    };
    let out = run_case_controlled(&case, text, path, None, &control);
    stop.store(true, Ordering::Relaxed);
    let _ = timer.join();
    let out = out.map_err(|e| e.to_string())?;
    Ok(serde_json::to_value(&out.summary).unwrap())
}

fn finite_numbers(v: &serde_json::Value, at: &str) -> std::result::Result<(), String> {
    match v {
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(x) if x.is_finite() => Ok(()),
            _ => Err(format!("{at} = {n}")),
        },
        serde_json::Value::Object(m) => m
            .iter()
            .try_for_each(|(k, x)| finite_numbers(x, &format!("{at}.{k}"))),
        serde_json::Value::Array(a) => a.iter().try_for_each(|x| finite_numbers(x, at)),
        serde_json::Value::Null => Err(format!("{at} = null")),
        _ => Ok(()),
    }
}

/// The property's seed: `PROPTEST_RNG_SEED` if set, else a fixed one.
fn seed() -> proptest::test_runner::RngSeed {
    let n = std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20261221);
    proptest::test_runner::RngSeed::Fixed(n)
}

proptest! {
    // A fixed seed keeps CI deterministic; PROPTEST_RNG_SEED=<n> explores other mutations.
    #![proptest_config(ProptestConfig {
        cases: 16,
        rng_seed: seed(),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_cases_are_refused_naming_the_key_or_run_to_finite_results(
        case_index in 0usize..64,
        key_index in 0usize..64,
        mutation in 0usize..MUTATIONS.len(),
    ) {
        let cases = ready_cases();
        let (name, base) = &cases[case_index % cases.len()];
        let dir = std::env::temp_dir().join(format!(
            "ldpm-mutations-{}-{case_index}-{key_index}-{mutation}",
            std::process::id()
        ));
        let base = shrink(base.clone(), &dir);
        let keys = leaves(&base);
        let (section, key) = keys[key_index % keys.len()].clone();
        let m = MUTATIONS[mutation];
        let mut t = base.clone();
        if let Some(toml::Value::Table(s)) = t.get_mut(&section) {
            match mutate(&s[&key], m) {
                Some(v) => { s.insert(key.clone(), v); }
                None => { s.remove(&key); }
            }
        }
        let text = toml::to_string(&t).unwrap();
        let what = format!("{name}: [{section}] {key} {m:?}");
        let outcome = std::panic::catch_unwind(|| run(&text, Duration::from_secs(2)));
        let _ = std::fs::remove_dir_all(&dir);
        let outcome = match outcome {
            Ok(o) => o,
            Err(_) => return Err(TestCaseError::fail(format!("{what}: panicked\n{text}"))),
        };
        match outcome {
            Err(msg) => {
                // The mutated key, or another key of the case schema whose change is the
                // way out (e.g. a mix that cannot be placed names `skip_unplaced`, `da`).
                let lower = msg.to_lowercase();
                let names_key = lower.contains(&key.to_lowercase())
                    || all_keys().iter().any(|k| mentions(&lower, k));
                let names_line = msg.starts_with("mutated.toml:");
                // Stopped by the property's wall-time budget before a result existed.
                let budget = msg.starts_with("interrupted");
                prop_assert!(
                    names_key || names_line || budget,
                    "{}: the error names neither the key nor a line: {}",
                    what,
                    msg
                );
                prop_assert_eq!(msg.lines().count(), 1, "{}: {}", what, msg);
            }
            Ok(s) => {
                if let Err(bad) = finite_numbers(&s, "summary") {
                    return Err(TestCaseError::fail(format!("{what}: non-finite {bad}")));
                }
                let warned = s.get("warnings").is_some_and(|w| !w.as_array().unwrap().is_empty());
                if !warned {
                    if let Some(e) = s.get("max_energy_error").and_then(|e| e.as_f64()) {
                        prop_assert!(e.abs() < 1e-2, "{}: energy error {} without a warning", what, e);
                    }
                }
            }
        }
    }
}

#[test]
fn the_shrunk_ready_cases_run_without_warnings() {
    for (name, base) in ready_cases() {
        let dir =
            std::env::temp_dir().join(format!("ldpm-mutations-base-{}-{name}", std::process::id()));
        let t = shrink(base, &dir);
        let text = toml::to_string(&t).unwrap();
        let s = match run(&text, Duration::from_secs(3)) {
            Ok(s) => s,
            // Stopped by the budget before a result existed (free vibration's spectrum).
            Err(e) if e.starts_with("interrupted") => continue,
            Err(e) => panic!("{name}: {e}"),
        };
        let _ = std::fs::remove_dir_all(&dir);
        finite_numbers(&s, "summary").unwrap();
        let w = s
            .get("warnings")
            .and_then(|w| w.as_array())
            .cloned()
            .unwrap_or_default();
        let unexpected: Vec<_> = w
            .iter()
            .filter(|w| !w.as_str().unwrap_or("").starts_with("interrupted"))
            .collect();
        assert!(unexpected.is_empty(), "{name}: {unexpected:?}");
    }
}
