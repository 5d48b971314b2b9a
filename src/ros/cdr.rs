//! CDR, as ROS 2 puts it in a bag: a 4-byte encapsulation header (representation id,
//! then 2 option bytes), then the message in plain CDR, aligned from the byte after the
//! header. The body is `cdr-encoding`'s (the serde CDR of RustDDS); the header is ours.

use byteorder::{BigEndian, LittleEndian};
use serde::{de::DeserializeOwned, Serialize};

/// Representation id of little-endian plain CDR (`CDR_LE`), what ROS 2 writes on x86 and
/// ARM.
const CDR_LE: [u8; 2] = [0x00, 0x01];
/// Big-endian plain CDR (`CDR_BE`), accepted on reading.
const CDR_BE: [u8; 2] = [0x00, 0x00];

/// The message as a bag stores it: `CDR_LE`, no options, the body.
pub fn encode<T: Serialize>(msg: &T) -> Vec<u8> {
    let mut out = vec![CDR_LE[0], CDR_LE[1], 0, 0];
    // Serialising plain structs of numbers, strings and sequences into a Vec cannot fail.
    let body = cdr_encoding::to_vec::<T, LittleEndian>(msg).expect("CDR of a plain struct");
    out.extend_from_slice(&body);
    out
}

/// A message from its bag bytes. Every length inside is checked against the bytes there
/// are (a string or sequence longer than the record is an error, never an allocation).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    if bytes.len() < 4 {
        return Err(format!(
            "{} bytes is shorter than the 4-byte CDR encapsulation header",
            bytes.len()
        ));
    }
    let (head, body) = bytes.split_at(4);
    let decoded = match [head[0], head[1]] {
        CDR_LE => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        CDR_BE => cdr_encoding::from_bytes::<T, BigEndian>(body),
        other => {
            return Err(format!(
                "encapsulation {:02x} {:02x} is not plain CDR (00 00 big-endian or 00 01 little-endian)",
                other[0], other[1]
            ))
        }
    };
    decoded.map(|(m, _)| m).map_err(|e| match e {
        cdr_encoding::Error::Eof => {
            "the message ends before its fields do (truncated, or a length longer than the record)"
                .to_string()
        }
        e => e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros::msg::{Float64, Header, Path, Time};

    #[test]
    fn a_string_longer_than_the_record_is_refused_not_allocated() {
        let mut b = encode(&Header {
            stamp: Time { sec: 1, nanosec: 2 },
            frame_id: "map".into(),
        });
        // frame_id's length sits after the 8-byte stamp: claim 4 GB.
        b[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = decode::<Header>(&b).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
    }

    #[test]
    fn a_huge_sequence_count_is_refused() {
        let mut b = encode(&Path::default());
        let n = b.len();
        b[n - 4..].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode::<Path>(&b).is_err());
    }

    #[test]
    fn little_endian_float_is_the_ieee_bytes_after_the_header() {
        let b = encode(&Float64 { data: 1.5 });
        assert_eq!(&b[..4], &[0, 1, 0, 0]);
        assert_eq!(&b[4..], &1.5f64.to_le_bytes());
        assert_eq!(decode::<Float64>(&b).unwrap().data, 1.5);
        assert!(decode::<Float64>(&[0, 1]).is_err());
        assert!(decode::<Float64>(&[7, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]).is_err());
    }
}
