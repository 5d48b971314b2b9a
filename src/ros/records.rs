//! The four MCAP records a bag reader needs (schema, channel, message, chunk), parsed
//! from a record's body with every length checked against the bytes there are.
//!
//! `mcap`'s own `parse_record` reserves each string's stated length before reading it (a
//! 4 GB claim is a 4 GB allocation; found by fuzz/bag_mcap), so its linear reader frames
//! the records (capped) and this module reads them.

/// Opcodes (MCAP specification, "Records").
pub const SCHEMA: u8 = 0x03;
/// Channel record.
pub const CHANNEL: u8 = 0x04;
/// Message record.
pub const MESSAGE: u8 = 0x05;
/// Chunk record.
pub const CHUNK: u8 = 0x06;

/// A parsed record; those a reader of messages does not need are `Other`.
#[derive(Debug, PartialEq)]
pub enum Rec<'a> {
    /// A schema: its id and name (the message type).
    Schema { id: u16, name: &'a str },
    /// A channel: its id, schema and topic, and its messages' encoding.
    Channel {
        id: u16,
        schema_id: u16,
        topic: &'a str,
        encoding: &'a str,
    },
    /// A message: its channel, sequence, receive time and bytes.
    Message {
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        data: &'a [u8],
    },
    /// A chunk: its stated uncompressed size and CRC, compression and compressed bytes.
    Chunk {
        uncompressed_size: u64,
        uncompressed_crc: u32,
        compression: &'a str,
        data: &'a [u8],
    },
    /// Any other record.
    Other,
}

/// A little-endian reader over a record's body that refuses to read past its end.
struct Rd<'a>(&'a [u8]);

impl<'a> Rd<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if n > self.0.len() {
            return Err(format!(
                "{what}: {n} bytes stated, {} left in the record",
                self.0.len()
            ));
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }

    fn u16(&mut self, what: &str) -> Result<u16, String> {
        Ok(u16::from_le_bytes(
            self.take(2, what)?.try_into().expect("2 bytes"),
        ))
    }

    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }

    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().expect("8 bytes"),
        ))
    }

    /// A `uint32`-prefixed UTF-8 string.
    fn string(&mut self, what: &str) -> Result<&'a str, String> {
        let n = self.u32(what)? as usize;
        std::str::from_utf8(self.take(n, what)?).map_err(|_| format!("{what}: not UTF-8"))
    }

    /// `uint64`-prefixed bytes.
    fn bytes64(&mut self, what: &str) -> Result<&'a [u8], String> {
        let n = usize::try_from(self.u64(what)?).unwrap_or(usize::MAX);
        self.take(n, what)
    }
}

/// Parses the body of a record of opcode `op`.
pub fn parse(op: u8, body: &[u8]) -> Result<Rec<'_>, String> {
    let mut r = Rd(body);
    Ok(match op {
        SCHEMA => Rec::Schema {
            id: r.u16("schema id")?,
            name: r.string("schema name")?,
        },
        CHANNEL => Rec::Channel {
            id: r.u16("channel id")?,
            schema_id: r.u16("channel schema id")?,
            topic: r.string("channel topic")?,
            encoding: r.string("channel message encoding")?,
        },
        MESSAGE => Rec::Message {
            channel_id: r.u16("message channel id")?,
            sequence: r.u32("message sequence")?,
            log_time: r.u64("message log time")?,
            data: {
                r.u64("message publish time")?;
                r.0
            },
        },
        CHUNK => {
            r.u64("chunk start time")?;
            r.u64("chunk end time")?;
            Rec::Chunk {
                uncompressed_size: r.u64("chunk uncompressed size")?,
                uncompressed_crc: r.u32("chunk CRC")?,
                compression: r.string("chunk compression")?,
                data: r.bytes64("chunk records")?,
            }
        }
        _ => Rec::Other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_string_longer_than_its_record_is_an_error() {
        let mut b = vec![1, 0];
        b.extend_from_slice(&u32::MAX.to_le_bytes());
        b.extend_from_slice(b"abc");
        let e = parse(SCHEMA, &b).unwrap_err();
        assert_eq!(
            e,
            "schema name: 4294967295 bytes stated, 3 left in the record"
        );
    }

    #[test]
    fn a_message_keeps_the_bytes_after_its_header() {
        let mut b = vec![7, 0, 2, 0, 0, 0];
        b.extend_from_slice(&5u64.to_le_bytes());
        b.extend_from_slice(&6u64.to_le_bytes());
        b.extend_from_slice(&[9, 9]);
        assert_eq!(
            parse(MESSAGE, &b).unwrap(),
            Rec::Message {
                channel_id: 7,
                sequence: 2,
                log_time: 5,
                data: &[9, 9]
            }
        );
        assert!(parse(MESSAGE, &b[..10]).is_err());
    }
}
