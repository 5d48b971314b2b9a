//! Parameter checking shared by every stage: one typed error naming the parameter, the
//! value and the reason, so the library rejects bad input itself and only the command line
//! maps the name to a flag — when one sets it (`max_speed` → `--max-speed`; `se2_step` has
//! none, and is named as a parameter).

/// A parameter outside its range, or an inconsistent combination.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid parameter {name} = {value}: {reason}")]
pub struct ParamError {
    /// Parameter name: the field name of the library's parameter struct. Not every
    /// parameter has a command-line flag; the CLI looks the name up among its flags.
    pub name: &'static str,
    /// The value given, as text.
    pub value: String,
    /// What the value must be.
    pub reason: &'static str,
}

/// A number whose decimal form is long (1e300 prints 301 digits) in scientific form.
fn short_number(v: String) -> String {
    match v.parse::<f64>() {
        Ok(x) if v.len() > 24 => format!("{x:e}"),
        _ => v,
    }
}

impl ParamError {
    /// An error for `name` with `value`.
    pub fn new(name: &'static str, value: impl std::fmt::Display, reason: &'static str) -> Self {
        ParamError {
            name,
            value: short_number(value.to_string()),
            reason,
        }
    }

    /// The name spelt as a command-line flag (`--max-speed`), whether or not the
    /// command line has that flag: the CLI only uses it after finding the flag among its
    /// own (`se2_step` would read `--se2-step`, which no command has).
    pub fn flag(&self) -> String {
        format!("--{}", self.name.replace('_', "-"))
    }
}

/// `Ok` if `v` is finite and > 0.
pub fn positive(name: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(name, v, "must be a positive finite number"))
    }
}

/// `Ok` if the optional limit `v` is unset, or positive, finite and at most `max`; `over`
/// is the refusal beyond it.
pub(crate) fn positive_at_most(
    name: &'static str,
    v: Option<f64>,
    max: f64,
    over: &'static str,
) -> Result<(), ParamError> {
    let Some(v) = v else {
        return Ok(());
    };
    positive(name, v)?;
    if v > max {
        return Err(ParamError::new(name, v, over));
    }
    Ok(())
}

/// `Ok` if `v` is finite and ≥ 0.
pub fn non_negative(name: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            v,
            "must be a non-negative finite number",
        ))
    }
}

/// Largest size any length parameter may have, metres (10 km): a robot, a distance or a
/// step beyond it is a typo, and squared or summed it would reach f64 infinity.
pub const MAX_SIZE: f64 = 1e4;

/// `Ok` if `v` is a positive finite size of at most [`MAX_SIZE`] metres.
pub fn size(name: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 && v <= MAX_SIZE {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            v,
            "must be a positive size of at most 10 km (10000 m)",
        ))
    }
}

/// `Ok` if `v` is a non-negative finite distance of at most [`MAX_SIZE`] metres.
pub fn distance(name: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && (0.0..=MAX_SIZE).contains(&v) {
        Ok(())
    } else {
        Err(ParamError::new(
            name,
            v,
            "must be a non-negative distance of at most 10 km (10000 m)",
        ))
    }
}

/// `Ok` if `v` lies in `[lo, hi]`.
pub fn within(name: &'static str, v: f64, lo: f64, hi: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(ParamError::new(name, v, "is out of its range"))
    }
}

/// Implements `FromStr` and `Display` for a unit enum from its names, so the command line
/// can parse it without the library knowing about any argument parser.
macro_rules! named_enum {
    ($ty:ty { $($name:literal => $variant:expr),+ $(,)? }) => {
        impl std::str::FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($name => Ok($variant),)+
                    _ => Err(format!(
                        "unknown value `{s}` (expected one of: {})",
                        [$($name),+].join(", ")
                    )),
                }
            }
        }
        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let name = match self {
                    $(v if *v == $variant => $name,)+
                    _ => unreachable!(),
                };
                f.write_str(name)
            }
        }
    };
}
pub(crate) use named_enum;
