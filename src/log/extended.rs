//! serde for numbers that may be infinite (a limit left unbounded): JSON has no infinity, so
//! `±inf` and NaN are written as the strings `"inf"`, `"-inf"` and `"nan"` (TOML's spelling),
//! and read back from them as from numbers (a TOML file's `inf` is a number already). Use as
//! `#[serde(with = "crate::log::extended")]` on an `f64`, `extended::option` on an
//! `Option<f64>`.

use serde::{Deserialize, Deserializer, Serializer};

#[derive(Deserialize)]
#[serde(untagged)]
enum Number {
    Value(f64),
    Text(String),
}

fn parse<E: serde::de::Error>(n: Number) -> Result<f64, E> {
    match n {
        Number::Value(x) => Ok(x),
        Number::Text(t) => match t.as_str() {
            "inf" | "+inf" | "infinity" => Ok(f64::INFINITY),
            "-inf" | "-infinity" => Ok(f64::NEG_INFINITY),
            "nan" | "NaN" => Ok(f64::NAN),
            other => Err(E::custom(format!(
                "'{other}' is not a number (give a number, \"inf\" or \"-inf\")"
            ))),
        },
    }
}

fn write<S: Serializer>(x: f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(x)
    } else if x.is_nan() {
        s.serialize_str("nan")
    } else if x > 0.0 {
        s.serialize_str("inf")
    } else {
        s.serialize_str("-inf")
    }
}

/// Writes `x`, a non-finite one as its name.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    write(*x, s)
}

/// Reads a number or the name of a non-finite one.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    parse(Number::deserialize(d)?)
}

/// The same for an `Option<f64>` (`None`: `null`, or the field left out with
/// `#[serde(default)]`).
pub mod option {
    use super::{parse, write, Number};
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `x`, a non-finite one as its name, `None` as `null`.
    pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match x {
            Some(x) => write(*x, s),
            None => s.serialize_none(),
        }
    }

    /// Reads `null`, a number or the name of a non-finite one.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Option::<Number>::deserialize(d)?.map(parse).transpose()
    }
}

#[cfg(test)]
mod tests {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Limits {
        #[serde(with = "super")]
        time: f64,
        #[serde(default, with = "super::option")]
        rate: Option<f64>,
    }

    #[test]
    fn infinite_limits_round_trip_through_json_and_read_from_toml() {
        for limits in [
            Limits {
                time: f64::INFINITY,
                rate: Some(f64::NEG_INFINITY),
            },
            Limits {
                time: 0.5,
                rate: None,
            },
        ] {
            let json = serde_json::to_string(&limits).unwrap();
            assert_eq!(serde_json::from_str::<Limits>(&json).unwrap(), limits);
        }
        let toml: Limits = toml::from_str("time = inf\nrate = 2.5\n").unwrap();
        assert_eq!(toml.time, f64::INFINITY);
        assert_eq!(toml.rate, Some(2.5));
        assert!(serde_json::from_str::<Limits>(r#"{"time": "lots"}"#).is_err());
    }
}
