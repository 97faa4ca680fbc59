//! Wording of user errors shared by every loader: where in a TOML file an error is, and which
//! known name a misspelt one was probably meant to be.

/// A TOML error with its line and column (1-based) and the offending line. For an unknown key
/// the parser points at its table; the key's own line is found and reported instead.
pub fn toml_message(text: &str, error: &toml::de::Error) -> String {
    let message = error.message().trim().to_string();
    let unknown_key = message
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split('`').next());
    let key_line = unknown_key.and_then(|key| {
        text.lines().position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with('='))
        })
    });
    let located = match (key_line, error.span()) {
        (Some(line), _) => Some((
            line + 1,
            text.lines()
                .nth(line)
                .map_or(0, |l| l.len() - l.trim_start().len())
                + 1,
        )),
        (None, Some(span)) => {
            let before = &text[..span.start.min(text.len())];
            Some((
                before.matches('\n').count() + 1,
                before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1,
            ))
        }
        (None, None) => None,
    };
    match located {
        Some((line, column)) => {
            let source_line = text.lines().nth(line - 1).unwrap_or("").trim();
            let shown: String = source_line.chars().take(120).collect();
            let more = if shown.len() < source_line.len() {
                "…"
            } else {
                ""
            };
            format!("line {line}, column {column}: {message} (at `{shown}{more}`)")
        }
        None => message,
    }
}

/// ` (did you mean 'x'?)` for the candidate nearest to `name` by edit distance, if close.
pub fn closest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    let distance = |a: &str, b: &str| {
        let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for i in 1..=a.len() {
            let mut previous = row[0];
            row[0] = i;
            for j in 1..=b.len() {
                let current = row[j];
                row[j] = (row[j] + 1)
                    .min(row[j - 1] + 1)
                    .min(previous + usize::from(a[i - 1] != b[j - 1]));
                previous = current;
            }
        }
        row[b.len()]
    };
    candidates
        .map(|c| (distance(name, c), c))
        .filter(|(d, c)| *d <= 3.max(c.len() / 3))
        .min()
        .map_or(String::new(), |(_, c)| format!(" (did you mean '{c}'?)"))
}

/// The message of an unknown top-level key of a TOML file, worded as the parser words its own
/// unknown fields (with `toml_message`'s line, column and source line).
pub fn unknown_key_message(text: &str, key: &str, known: &[&str]) -> String {
    let line = text.lines().position(|l| {
        let l = l.trim_start();
        let bare = l.strip_prefix('[').map_or(l, |t| t.trim_start_matches('['));
        bare.strip_prefix(key)
            .is_some_and(|r| r.trim_start().starts_with(['=', ']', '.']))
    });
    let expected = known
        .iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let hint = closest(key, known.iter().copied());
    let message = format!("unknown field `{key}`{hint}, expected one of {expected}");
    match line {
        Some(i) => {
            let source = text.lines().nth(i).unwrap_or("").trim();
            let shown: String = source.chars().take(120).collect();
            let column = text
                .lines()
                .nth(i)
                .map_or(0, |l| l.len() - l.trim_start().len())
                + 1;
            format!("line {}, column {column}: {message} (at `{shown}`)", i + 1)
        }
        None => message,
    }
}
