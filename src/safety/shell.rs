//! POSIX shell quoting for the scripts mobman generates (the Slurm job array, its merge job and
//! the submit script): every interpolated word is one single-quoted word, whatever it holds, so
//! that `$(…)`, backticks, quotes, spaces and `;` in a path are data, never code. A path with a
//! newline or a NUL is refused: Slurm reads `#SBATCH` directives line by line, so a newline
//! could add one even inside quotes, and no argument of a process can hold a NUL.

use std::path::Path;

/// Why a word cannot go into a generated script.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what} {shown:?} holds a {character}: it cannot go into a generated shell script (rename it, or give another folder)")]
pub struct UnquotableWord {
    /// What the word is (`--out`, `the mobman binary`, …).
    pub what: String,
    /// The word, as Rust's debug format shows it (its control characters escaped).
    pub shown: String,
    /// `newline`, `carriage return` or `NUL`.
    pub character: &'static str,
}

/// The word `text` as one POSIX shell word: `'…'` with every `'` written `'\''`. A word of only
/// safe characters (letters, digits and `-_./:=%+,@`) is left as it is, for readable scripts.
///
/// ```
/// use mobman::safety::shell::quote;
/// assert_eq!(quote("out/sweep_1").unwrap(), "out/sweep_1");
/// assert_eq!(quote("o $(touch x)").unwrap(), "'o $(touch x)'");
/// assert_eq!(quote("it's").unwrap(), r"'it'\''s'");
/// assert!(quote("a\nb").is_err());
/// ```
pub fn quote(text: &str) -> Result<String, UnquotableWord> {
    quote_as(text, "the word")
}

/// [`quote`], naming the word `what` in the error.
pub fn quote_as(text: &str, what: &str) -> Result<String, UnquotableWord> {
    let bad = [('\n', "newline"), ('\r', "carriage return"), ('\0', "NUL")];
    if let Some((_, character)) = bad.iter().find(|(c, _)| text.contains(*c)) {
        return Err(UnquotableWord {
            what: what.to_string(),
            shown: text.to_string(),
            character,
        });
    }
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_./:=%+,@".contains(c);
    if !text.is_empty() && text.chars().all(safe) {
        return Ok(text.to_string());
    }
    Ok(format!("'{}'", text.replace('\'', r"'\''")))
}

/// [`quote_as`] of a path, which must be valid UTF-8 to be written into a script.
pub fn quote_path(path: &Path, what: &str) -> Result<String, UnquotableWord> {
    match path.to_str() {
        Some(text) => quote_as(text, what),
        None => Err(UnquotableWord {
            what: what.to_string(),
            shown: path.display().to_string(),
            character: "byte that is not UTF-8",
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::quote;
    use proptest::prelude::*;

    /// What `sh` makes of `word` as the argument of `printf %s`.
    fn through_sh(word: &str) -> String {
        let out = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!("printf %s {word}"))
            .output()
            .expect("sh runs");
        assert!(out.status.success(), "sh failed on {word}");
        String::from_utf8(out.stdout).expect("utf-8")
    }

    #[test]
    fn hostile_words_reach_the_program_unchanged() {
        for word in [
            "o $(touch x)",
            "`touch x`",
            "a'b\"c",
            "; rm -rf ~",
            "$HOME",
            "*",
            "-n",
            "",
            "x\\y",
            "ä ö",
        ] {
            assert_eq!(through_sh(&quote(word).expect("quotable")), word);
        }
    }

    #[test]
    fn newlines_and_nul_are_refused() {
        for word in ["a\nb", "a\rb", "a\0b", "x\n#SBATCH --wrap=id"] {
            let e = quote(word).expect_err("refused");
            assert!(e.to_string().contains("generated shell script"), "{e}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Any word without a newline, a carriage return or a NUL is one word to the shell, equal
        /// to itself.
        #[test]
        fn any_printable_word_round_trips(word in "[^\n\r\x00]{0,24}") {
            prop_assert_eq!(through_sh(&quote(&word).expect("quotable")), word);
        }
    }
}
