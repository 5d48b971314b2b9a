//! Reading a rosbag2 bag: a folder with `metadata.yaml` and its MCAP files, or one
//! `.mcap` file. The files are streamed through `mcap`'s sans-IO linear reader with every
//! record (and every decompressed chunk) capped, so a bag of any size is read in bounded
//! memory and a malformed one is an error, not an allocation.

use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};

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
    let opts = LinearReaderOptions::default()
        .with_record_length_limit(max_record)
        .with_validate_chunk_crcs(true)
        .with_prevalidate_chunk_crcs(true);
    let mut reader = LinearReader::new_with_options(opts);
    let mut schemas: HashMap<u16, String> = HashMap::new();
    let mut channels: HashMap<u16, ChannelInfo> = HashMap::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(bad)? {
            LinearReadEvent::ReadRequest(n) => {
                let buf = reader.insert(n);
                let got = f.read(buf).map_err(io)?;
                reader.notify_read(got);
            }
            LinearReadEvent::Record { data, opcode } => {
                match mcap::parse_record(opcode, data).map_err(bad)? {
                    Record::Schema { header, .. } => {
                        schemas.insert(header.id, header.name);
                    }
                    Record::Channel(c) => {
                        let info = ChannelInfo {
                            topic: c.topic,
                            msg_type: schemas.get(&c.schema_id).cloned().unwrap_or_default(),
                            encoding: c.message_encoding,
                        };
                        if !channels_seen.iter().any(|s| s.topic == info.topic) {
                            channels_seen.push(info.clone());
                        }
                        channels.insert(c.id, info);
                    }
                    Record::Message { header, data } => {
                        let Some(channel) = channels.get(&header.channel_id) else {
                            return Err(BagError::Mcap {
                                path: file.to_path_buf(),
                                message: format!(
                                    "message {} names channel {}, which no channel record declared before it",
                                    header.sequence, header.channel_id
                                ),
                            });
                        };
                        visit(Message {
                            channel,
                            log_time: header.log_time,
                            data: &data,
                        })?;
                    }
                    _ => {}
                }
            }
        }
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
