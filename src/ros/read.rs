//! Reading a rosbag2 bag: a folder with `metadata.yaml` and its MCAP files, or one
//! `.mcap` file. The files are streamed through `mcap`'s sans-IO linear reader with every
//! record (and every decompressed chunk) capped, so a bag of any size is read in bounded
//! memory and a malformed one is an error, not an allocation.

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::records::{self, Rec};
use super::BagError;

/// The MCAP files of a bag: those `metadata.yaml` lists (a folder), or the file itself.
pub fn bag_files(path: &Path, max_file_bytes: u64) -> Result<Vec<PathBuf>, BagError> {
    let meta = std::fs::metadata(path).map_err(|source| BagError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if !meta.is_dir() {
        return Ok(vec![path.to_path_buf()]);
    }
    let yaml_path = path.join("metadata.yaml");
    let text = crate::input::read_text_capped(&yaml_path, max_file_bytes, "--max-file-bytes")
        .map_err(|source| BagError::Io {
            path: yaml_path.clone(),
            source,
        })?;
    let info = parse_metadata(&text).map_err(|message| BagError::Metadata {
        path: yaml_path.clone(),
        message,
    })?;
    if info.storage_identifier != "mcap" {
        return Err(BagError::Metadata {
            path: yaml_path,
            message: format!(
                "storage_identifier `{}`: only MCAP bags are read (rosbag2's default since Iron; convert with `ros2 bag convert` to storage mcap)",
                info.storage_identifier
            ),
        });
    }
    if !info.compression_mode.is_empty() && !info.compression_mode.eq_ignore_ascii_case("none") {
        return Err(BagError::Metadata {
            path: yaml_path,
            message: format!(
                "compression_mode `{}`: whole-file or per-message compression is not read (MCAP's own chunk compression is)",
                info.compression_mode
            ),
        });
    }
    if info.relative_file_paths.is_empty() {
        return Err(BagError::Metadata {
            path: yaml_path,
            message: "relative_file_paths is empty: the bag has no storage file".into(),
        });
    }
    Ok(info
        .relative_file_paths
        .iter()
        .map(|f| {
            // rosbag2 has written both `bag_0.mcap` and `bag/bag_0.mcap`; the file sits in
            // the folder either way.
            let name = Path::new(f).file_name().unwrap_or(f.as_ref());
            path.join(name)
        })
        .collect())
}

/// The keys of `metadata.yaml` this reader needs.
#[derive(serde::Deserialize)]
struct Metadata {
    rosbag2_bagfile_information: Info,
}

#[derive(serde::Deserialize)]
struct Info {
    storage_identifier: String,
    #[serde(default)]
    relative_file_paths: Vec<String>,
    #[serde(default)]
    compression_mode: String,
}

fn parse_metadata(text: &str) -> Result<Info, String> {
    serde_saphyr::from_str::<Metadata>(text)
        .map(|m| m.rosbag2_bagfile_information)
        .map_err(|e| e.to_string())
}

/// A channel as the reader knows it.
#[derive(Clone, Debug)]
pub struct ChannelInfo {
    /// Topic.
    pub topic: String,
    /// Schema name (the message type, `nav_msgs/msg/Path`); empty without a schema.
    pub msg_type: String,
    /// Message encoding (`cdr`).
    pub encoding: String,
}

/// One message of a bag, handed to the caller's visitor.
pub struct Message<'a> {
    /// Its channel.
    pub channel: &'a ChannelInfo,
    /// Receive time, nanoseconds.
    pub log_time: u64,
    /// The serialized message.
    pub data: &'a [u8],
}

/// Where the MCAP bytes come from: a bag's file, or bytes in memory (named for errors).
pub enum Input<'a> {
    /// An MCAP file, opened only if it is a regular file.
    File(PathBuf),
    /// MCAP bytes, and the name errors give them.
    Bytes(&'a Path, &'a [u8]),
}

/// Calls `visit` with every message of every input, in order. Records, chunks and
/// decompressed chunks longer than `max_record` bytes are refused.
pub fn for_each_message(
    inputs: &[Input<'_>],
    max_record: usize,
    mut visit: impl FnMut(Message<'_>) -> Result<(), BagError>,
    channels_seen: &mut Vec<ChannelInfo>,
) -> Result<(), BagError> {
    for input in inputs {
        match input {
            Input::File(file) => {
                let f = crate::input::open_regular(file).map_err(|source| BagError::Io {
                    path: file.to_path_buf(),
                    source,
                })?;
                read_stream(file, f, max_record, &mut visit, channels_seen)?;
            }
            Input::Bytes(name, bytes) => {
                read_stream(name, *bytes, max_record, &mut visit, channels_seen)?;
            }
        }
    }
    Ok(())
}

fn read_stream(
    file: &Path,
    mut f: impl Read,
    max_record: usize,
    visit: &mut impl FnMut(Message<'_>) -> Result<(), BagError>,
    channels_seen: &mut Vec<ChannelInfo>,
) -> Result<(), BagError> {
    let io = |source| BagError::Io {
        path: file.to_path_buf(),
        source,
    };
    let bad = |e: mcap::McapError| BagError::Mcap {
        path: file.to_path_buf(),
        message: e.to_string(),
    };
    // Chunks come out whole (capped like every record) and are opened by `chunk_records`.
    let opts = LinearReaderOptions::default()
        .with_record_length_limit(max_record)
        .with_emit_chunks(true);
    let mut reader = LinearReader::new_with_options(opts);
    let mut state = State::default();
    while let Some(event) = reader.next_event() {
        match event.map_err(bad)? {
            LinearReadEvent::ReadRequest(n) => {
                let buf = reader.insert(n);
                let got = f.read(buf).map_err(io)?;
                reader.notify_read(got);
            }
            LinearReadEvent::Record { data, opcode } => {
                let done = match records::parse(opcode, data) {
                    Ok(Rec::Chunk {
                        uncompressed_size,
                        uncompressed_crc,
                        compression,
                        data,
                    }) => open_chunk(
                        uncompressed_size,
                        uncompressed_crc,
                        compression,
                        data,
                        max_record,
                    )
                    .map_err(Inner::Bad)
                    .and_then(|body| {
                        for_chunk_record(&body, |op, rec| {
                            state.record(op, rec, visit, channels_seen)
                        })
                    }),
                    Ok(_) => state.record(opcode, data, visit, channels_seen),
                    Err(m) => Err(Inner::Bad(m)),
                };
                done.map_err(|e| match e {
                    Inner::Bag(e) => e,
                    Inner::Bad(message) => BagError::Mcap {
                        path: file.to_path_buf(),
                        message,
                    },
                })?;
            }
        }
    }
    Ok(())
}

/// The schemas and channels of one MCAP file, as its records declare them.
#[derive(Default)]
struct State {
    schemas: HashMap<u16, String>,
    channels: HashMap<u16, ChannelInfo>,
}

/// A failure inside a record: the visitor's own error, or a malformed record.
enum Inner {
    Bag(BagError),
    Bad(String),
}

impl State {
    /// Takes in one record outside or inside a chunk: schemas and channels are noted,
    /// messages handed to `visit`, everything else skipped.
    fn record(
        &mut self,
        opcode: u8,
        data: &[u8],
        visit: &mut impl FnMut(Message<'_>) -> Result<(), BagError>,
        channels_seen: &mut Vec<ChannelInfo>,
    ) -> Result<(), Inner> {
        match records::parse(opcode, data).map_err(Inner::Bad)? {
            Rec::Schema { id, name } => {
                self.schemas.insert(id, name.to_string());
            }
            Rec::Channel {
                id,
                schema_id,
                topic,
                encoding,
            } => {
                let info = ChannelInfo {
                    topic: topic.to_string(),
                    msg_type: self.schemas.get(&schema_id).cloned().unwrap_or_default(),
                    encoding: encoding.to_string(),
                };
                if !channels_seen.iter().any(|s| s.topic == info.topic) {
                    channels_seen.push(info.clone());
                }
                self.channels.insert(id, info);
            }
            Rec::Message {
                channel_id,
                sequence,
                log_time,
                data,
            } => {
                let Some(channel) = self.channels.get(&channel_id) else {
                    return Err(Inner::Bad(format!(
                        "message {sequence} names channel {channel_id}, which no channel record declared before it"
                    )));
                };
                visit(Message {
                    channel,
                    log_time,
                    data,
                })
                .map_err(Inner::Bag)?;
            }
            Rec::Chunk { .. } => {
                return Err(Inner::Bad("a chunk inside a chunk".into()));
            }
            Rec::Other => {}
        }
        Ok(())
    }
}

/// The records of a chunk, decompressed: at most `uncompressed_size` bytes, itself at
/// most `max_record`, checked against the chunk's CRC when it has one.
fn open_chunk(
    uncompressed_size: u64,
    crc: u32,
    compression: &str,
    data: &[u8],
    max_record: usize,
) -> Result<Vec<u8>, String> {
    let size = usize::try_from(uncompressed_size)
        .ok()
        .filter(|&n| n <= max_record)
        .ok_or_else(|| {
            format!(
                "a chunk of {} bytes uncompressed is more than the limit of {max_record} (--max-file-bytes)",
                uncompressed_size
            )
        })?;
    let body = match compression {
        "" => data.to_vec(),
        "zstd" => zstd::bulk::decompress(data, size).map_err(|e| format!("zstd chunk: {e}"))?,
        "lz4" => {
            let mut out = Vec::new();
            let d = lz4::Decoder::new(data).map_err(|e| format!("lz4 chunk: {e}"))?;
            d.take(size as u64 + 1)
                .read_to_end(&mut out)
                .map_err(|e| format!("lz4 chunk: {e}"))?;
            out
        }
        other => return Err(format!("chunk compression `{other}` is not zstd or lz4")),
    };
    if body.len() != size {
        return Err(format!(
            "a chunk states {size} bytes uncompressed but holds {}",
            body.len()
        ));
    }
    if crc != 0 && crc32fast::hash(&body) != crc {
        return Err("a chunk's CRC does not match its records".into());
    }
    Ok(body)
}

/// Calls `each` with the opcode and body of every record of a chunk, each length checked
/// against what the chunk holds.
fn for_chunk_record(
    body: &[u8],
    mut each: impl FnMut(u8, &[u8]) -> Result<(), Inner>,
) -> Result<(), Inner> {
    let mut rest = body;
    while !rest.is_empty() {
        let Some((head, tail)) = rest.split_first_chunk::<9>() else {
            return Err(Inner::Bad(format!(
                "a chunk ends inside a record header ({} bytes left)",
                rest.len()
            )));
        };
        let len = u64::from_le_bytes(head[1..].try_into().expect("8 bytes"));
        let len = usize::try_from(len)
            .ok()
            .filter(|&n| n <= tail.len())
            .ok_or_else(|| {
                Inner::Bad(format!(
                    "a record of {len} bytes is longer than the {} bytes left in its chunk",
                    tail.len()
                ))
            })?;
        let (rec, next) = tail.split_at(len);
        each(head[0], rec)?;
        rest = next;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metadata_keys_rosbag2_writes_are_read() {
        let text = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  relative_file_paths:\n    - run_0.mcap\n  compression_mode: ''\n  duration:\n    nanoseconds: 1\n";
        let i = parse_metadata(text).unwrap();
        assert_eq!(i.storage_identifier, "mcap");
        assert_eq!(i.relative_file_paths, vec!["run_0.mcap"]);
        assert!(parse_metadata("version: 5\n").is_err());
    }
}
