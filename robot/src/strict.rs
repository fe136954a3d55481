//! Arrays of numbers read exactly: a description's (or a scene's) `[min, max]` with a third
//! number, or a position with four, is refused rather than cut to size.

/// A TOML array of exactly `N` numbers (for `#[serde(deserialize_with = …)]`).
pub fn array<'de, D: serde::Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v = <std::vec::Vec<f64> as serde::Deserialize>::deserialize(d)?;
    <[f64; N]>::try_from(v.as_slice())
        .map_err(|_| serde::de::Error::custom(std::format!("{} numbers where exactly {N} are needed", v.len())))
}
