//! Versioned binary snapshots of whole simulations and tasks (for pickling and copying): a
//! header — format name, format version, the kind of object, the crate version that wrote it —
//! followed by the object in postcard (serde, exact for f64). A snapshot of another format
//! version is refused with an error that says so, never read as garbage.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use tendon_core::CoreError;

/// Name of the format.
pub const FORMAT: &str = "tendon_env.snapshot";
/// Version of the format; bump it whenever a saved type changes shape.
/// 2: object yaw, thumb pad tilt, episode pad pose and plant model error. 4: a pinch task's
/// privileged observation mode. 5: the rapier plant's physics-rate state (ticks per physics step,
/// implicit tendon springs) and rapier patch 0003's multibody stiffness. 6: a pinch task's
/// stiffness action (its config's range; the previous action and the actions in flight hold 7).
pub const VERSION: u32 = 6;

#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    version: u32,
    kind: String,
    writer: String,
}

fn error(value: impl ToString, reason: impl Into<String>) -> CoreError {
    CoreError::InvalidParameter { field: "snapshot".into(), value: value.to_string(), reason: reason.into() }
}

/// `value` (a `kind`, e.g. "Pinch") as snapshot bytes.
pub fn to_bytes<T: Serialize>(kind: &str, value: &T) -> Result<Vec<u8>, CoreError> {
    let header =
        Header { format: FORMAT.into(), version: VERSION, kind: kind.into(), writer: env!("CARGO_PKG_VERSION").into() };
    let mut out = postcard::to_allocvec(&header).map_err(|e| error(kind, e.to_string()))?;
    out.extend(postcard::to_allocvec(value).map_err(|e| error(kind, e.to_string()))?);
    Ok(out)
}

/// The `kind` saved in `bytes` by [`to_bytes`] of this format version.
pub fn from_bytes<T: DeserializeOwned>(kind: &str, bytes: &[u8]) -> Result<T, CoreError> {
    let (header, rest): (Header, &[u8]) =
        postcard::take_from_bytes(bytes).map_err(|_| error("?", format!("not a {FORMAT} (no valid header)")))?;
    if header.format != FORMAT {
        return Err(error(&header.format, format!("not a {FORMAT}")));
    }
    if header.version != VERSION {
        return Err(error(
            header.version,
            format!("format version {} (written by tendon_env {}) cannot be read by tendon_env {}, which reads format version {VERSION}", header.version, header.writer, env!("CARGO_PKG_VERSION")),
        ));
    }
    if header.kind != kind {
        return Err(error(&header.kind, format!("a snapshot of a {} cannot restore a {kind}", header.kind)));
    }
    postcard::from_bytes(rest).map_err(|e| error(kind, format!("corrupt snapshot: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_refusals() {
        let v = (1.0f64 / 3.0, vec![f64::MIN_POSITIVE, -0.0, 1e300]);
        let bytes = to_bytes("Pair", &v).unwrap();
        let back: (f64, Vec<f64>) = from_bytes("Pair", &bytes).unwrap();
        assert_eq!(back.0.to_bits(), v.0.to_bits());
        assert_eq!(
            back.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            v.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert!(from_bytes::<(f64, Vec<f64>)>("Other", &bytes).is_err());
        let old = postcard::to_allocvec(&Header {
            format: FORMAT.into(),
            version: 0,
            kind: "Pair".into(),
            writer: "0.0.1".into(),
        })
        .unwrap();
        match from_bytes::<(f64, Vec<f64>)>("Pair", &old) {
            Err(CoreError::InvalidParameter { reason, .. }) => assert!(reason.contains("format version 0"), "{reason}"),
            other => panic!("{:?}", other.is_ok()),
        }
        assert!(from_bytes::<u8>("Pair", b"garbage").is_err());
    }
}
