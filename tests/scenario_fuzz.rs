//! Fuzz-style test of the scenario parser: tens of thousands of hostile JSON and TOML documents
//! (truncated, corrupted, wrong types, huge numbers, NaN and infinity spelled every way, unknown
//! and missing keys, deep nesting) are either accepted as a valid scenario or rejected with an
//! error that names a field. Nothing panics.

mod common;

use common::Rng;
use snakepf::Scenario;
use snakepf::io::{
    ScenarioError, scenario_from_json, scenario_from_toml, scenario_to_json, scenario_to_toml,
};

type Paper = Scenario<4, 3, 6>;

/// Every accepted document must validate; every rejection must say where.
fn check(result: Result<Paper, ScenarioError>, document: &str) -> bool {
    match result {
        Ok(scenario) => {
            assert!(
                scenario.validate().is_ok(),
                "accepted an invalid scenario:\n{document}"
            );
            true
        }
        Err(ScenarioError::Parse { path, message }) => {
            assert!(
                !path.is_empty() && !message.is_empty(),
                "unnamed parse error for:\n{document}"
            );
            false
        }
        Err(ScenarioError::Invalid(error)) => {
            assert!(
                error.field_path().is_some(),
                "a validation error that names no field: {error}\n{document}"
            );
            false
        }
        Err(other) => panic!("unexpected error {other:?}"),
    }
}

const NUMBER_SPELLINGS: [&str; 16] = [
    "NaN",
    "nan",
    "-nan",
    "+nan",
    "inf",
    "-inf",
    "+inf",
    "Infinity",
    "-Infinity",
    "1e999",
    "-1e999",
    "1e308",
    "0",
    "-0.0",
    "4e-324",
    "18446744073709551616",
];

const JUNK: [&str; 10] = [
    "\"text\"",
    "true",
    "null",
    "[]",
    "{}",
    "[1, 2]",
    "{\"a\": 1}",
    "\"\"",
    "-",
    "'",
];

/// One mutation of a document, chosen by `rng`.
fn mutate(rng: &mut Rng, text: &str, is_json: bool) -> String {
    if text.lines().count() < 2 {
        return format!("{text}\n{}", JUNK[(rng.next_u64() % 10) as usize]);
    }
    let bytes = text.as_bytes();
    let at = |rng: &mut Rng| (rng.next_u64() as usize) % (bytes.len() + 1);
    match rng.next_u64() % 8 {
        // Truncate.
        0 => String::from_utf8_lossy(&bytes[..at(rng)]).into_owned(),
        // Flip a few bytes.
        1 => {
            let mut copy = bytes.to_vec();
            for _ in 0..(1 + rng.next_u64() % 4) {
                let i = (rng.next_u64() as usize) % copy.len();
                copy[i] = (rng.next_u64() % 128) as u8;
            }
            String::from_utf8_lossy(&copy).into_owned()
        }
        // Replace a number with a hostile spelling.
        2 | 3 => {
            let spelling = NUMBER_SPELLINGS[(rng.next_u64() % 16) as usize];
            replace_nth_number(text, rng, spelling)
        }
        // Replace a number with a value of the wrong type.
        4 => {
            let junk = JUNK[(rng.next_u64() % 10) as usize];
            replace_nth_number(text, rng, junk)
        }
        // Insert an unknown key.
        5 => {
            if is_json {
                text.replacen('{', "{\"surprise\": 1, ", 1 + (rng.next_u64() % 3) as usize)
            } else {
                let lines: Vec<&str> = text.lines().collect();
                let i = (rng.next_u64() as usize) % lines.len();
                let mut out = lines.clone();
                out.insert(i + 1, "surprise = 1");
                out.join("\n")
            }
        }
        // Delete a line (a key, or a table header).
        6 => {
            let lines: Vec<&str> = text.lines().collect();
            let i = (rng.next_u64() as usize) % lines.len();
            lines
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
        }
        // Deep nesting in place of a value.
        _ => {
            let depth = 1 + (rng.next_u64() % 5000) as usize;
            let nested = format!("{}1{}", "[".repeat(depth), "]".repeat(depth));
            replace_nth_number(text, rng, &nested)
        }
    }
}

/// `text` with its `k`-th numeric literal (k random) replaced by `with`.
fn replace_nth_number(text: &str, rng: &mut Rng, with: &str) -> String {
    let starts: Vec<usize> = text
        .char_indices()
        .filter(|&(i, c)| {
            (c.is_ascii_digit() || c == '-')
                && text[..i]
                    .chars()
                    .last()
                    .is_some_and(|p| p == ' ' || p == '[' || p == ',' || p == '\n')
        })
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return text.to_owned();
    }
    let start = starts[(rng.next_u64() as usize) % starts.len()];
    let end = text[start..]
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
        .map_or(text.len(), |n| start + n);
    format!("{}{}{}", &text[..start], with, &text[end..])
}

#[test]
fn hostile_documents_are_accepted_valid_or_rejected_with_a_field() {
    let paper = Paper::paper();
    let json = scenario_to_json(&paper).unwrap();
    let toml = scenario_to_toml(&paper).unwrap();
    let mut rng = Rng::new(0x5eed);
    let cases = 20_000;
    let mut accepted = 0;
    for case in 0..cases {
        // Apply one to three mutations.
        let is_json = case % 2 == 0;
        let mut document = if is_json { json.clone() } else { toml.clone() };
        for _ in 0..(1 + rng.next_u64() % 3) {
            document = mutate(&mut rng, &document, is_json);
        }
        let result = if is_json {
            scenario_from_json(&document)
        } else {
            scenario_from_toml(&document)
        };
        accepted += usize::from(check(result, &document));
    }
    // Most mutations break the document; some (a deleted blank line, -0.0 for 0) do not.
    assert!(
        accepted > 0 && accepted < cases / 2,
        "{accepted} of {cases} accepted"
    );
}

#[test]
fn arbitrary_bytes_never_panic() {
    let mut rng = Rng::new(7);
    for _ in 0..20_000 {
        let len = (rng.next_u64() % 200) as usize;
        let bytes: Vec<u8> = (0..len).map(|_| (rng.next_u64() % 256) as u8).collect();
        let text = String::from_utf8_lossy(&bytes);
        assert!(scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&text).is_err());
        assert!(scenario_from_toml::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&text).is_err());
    }
}

#[test]
fn extreme_nesting_is_an_error_not_a_stack_overflow() {
    for depth in [100, 1_000, 100_000] {
        let json = format!("{{\"robot\": {}1{}}}", "[".repeat(depth), "]".repeat(depth));
        assert!(scenario_from_json::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&json).is_err());
        let toml = format!("robot = {}1{}", "[".repeat(depth), "]".repeat(depth));
        assert!(scenario_from_toml::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&toml).is_err());
        let tables = format!(
            "[{}]\nx = 1",
            (0..depth.min(10_000))
                .map(|i| format!("t{i}"))
                .collect::<Vec<_>>()
                .join(".")
        );
        assert!(scenario_from_toml::<nalgebra::U4, nalgebra::U3, nalgebra::U6>(&tables).is_err());
    }
}
