//! Helpers shared by the top-level test files (`mod common;` in each).

/// `text` with every double-quoted string literal removed (a scenario's name or a JSON
/// string may say "nan"; the checks look for non-finite numbers outside them).
pub fn outside_strings(text: &str) -> String {
    let mut out = String::new();
    let (mut inside, mut escaped) = (false, false);
    for c in text.chars() {
        match (inside, escaped, c) {
            (true, true, _) => escaped = false,
            (true, false, '\\') => escaped = true,
            (true, false, '"') | (false, _, '"') => inside = !inside,
            (true, false, _) => {}
            (false, _, c) => out.push(c),
        }
    }
    out
}
