//! The per-mission journal: every accepted input, appended and fsync'd before it is applied,
//! so that a restarted daemon replays it and resumes.
//!
//! One file per mission, `<mission>.journal`, one record per line: `CRC JSON\n` where CRC is
//! the CRC-32 of the JSON, in hex. A crash in the middle of a write leaves a torn last line
//! (no newline, or a CRC that does not match): replay drops it and truncates the file there,
//! keeping every record before it.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use protocol::keys::MissionName;
use protocol::messages::CommittedPlan;
use protocol::{Plan, Utterance};
use serde::{Deserialize, Serialize};

/// One journalled input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Record {
    Utterance {
        /// 1-based position in the mission's dialogue.
        seq: u64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        id: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        label: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        speaker: Option<String>,
        utterance: Utterance,
        at_unix_ms: u64,
        /// The dialogue act, when the sender or the tagger gave one.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        act: Option<protocol::Act>,
        /// The chat line it was tagged from, when it came in on `chat`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        chat: Option<String>,
        /// It replaces the utterance with the same id (a person corrected a chat line's tags):
        /// replay honours it as the daemon did.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        correction: bool,
    },
    /// A chat line that gave no utterance, and why: kept so the audit trail holds every line
    /// the team wrote, and so a later correction with its id is known to be one.
    Untagged {
        id: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        speaker: Option<String>,
        chat: String,
        reason: String,
        at_unix_ms: u64,
    },
    /// A plan committed to the robots: the audit trail of what was sent to them, by whom, and
    /// what the validator said. `committed` is the answer the sender got, kept so that a repeat
    /// of the same commit id — after a restart too — gets it back instead of a second commit.
    /// (Records written before these fields existed hold only `seq`, `plan` and the time.)
    Commit {
        seq: u64,
        plan: Plan,
        at_unix_ms: u64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        id: Option<String>,
        /// Who committed: the request's `by` (Zenoh 1.10 does not expose the authenticated user
        /// of a sample or query to the receiver; a router's ACL decides who may commit at all).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        principal: Option<String>,
        /// The sample's attachment, when the sender gave one (bounded like every echo).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        attachment: Option<String>,
        /// Committed although the validator rejected it.
        #[serde(default)]
        force: bool,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        committed: Option<Box<CommittedPlan>>,
    },
}

/// What replay found for one mission.
#[derive(Debug, Clone, Default)]
pub struct Replayed {
    pub records: Vec<Record>,
    /// Bytes of a torn or corrupt tail that were dropped, if any.
    pub dropped_bytes: u64,
}

#[derive(Debug)]
pub struct Journal {
    dir: PathBuf,
    /// Open journals and the length of their intact prefix.
    files: BTreeMap<MissionName, (File, u64)>,
}

impl Journal {
    pub fn open(dir: &Path) -> std::io::Result<Journal> {
        std::fs::create_dir_all(dir)?;
        Ok(Journal { dir: dir.to_path_buf(), files: BTreeMap::new() })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn path(&self, mission: &MissionName) -> PathBuf {
        file_of(&self.dir, mission)
    }

    /// Reads one mission's journal (dropping a torn tail), or `None` if it has none: how an
    /// unloaded mission is reloaded.
    pub fn replay_mission(&mut self, mission: &MissionName) -> std::io::Result<Option<Replayed>> {
        let path = self.path(mission);
        if !path.exists() {
            return Ok(None);
        }
        self.files.remove(mission);
        replay_file(&path).map(Some)
    }

    /// Closes a mission's file, as it is unloaded: a daemon that has seen many missions holds
    /// files open only for those in memory.
    pub fn close(&mut self, mission: &MissionName) {
        self.files.remove(mission);
    }

    /// The journalled missions and when each last had a record appended (the file's
    /// modification time), without reading them: start-up reads only those it resumes.
    pub fn missions(&self) -> std::io::Result<Vec<(MissionName, std::time::SystemTime)>> {
        let mut out = Vec::new();
        for entry in std::fs::read_dir(&self.dir)? {
            let path = entry?.path();
            if path.extension().is_none_or(|x| x != "journal") {
                continue;
            }
            let Some(name) = path.file_stem().and_then(|s| s.to_str()).and_then(|s| MissionName::new(s).ok()) else {
                continue;
            };
            let modified = std::fs::metadata(&path)?.modified()?;
            out.push((name, modified));
        }
        out.sort();
        Ok(out)
    }

    /// Appends records and fsyncs them: when this returns Ok they survive a crash. When it
    /// fails (a full disk, an I/O error) the file is cut back to what it held before, so a
    /// partly written record never sits in front of later good ones; if even that fails the
    /// file is closed and reopened on the next append, and replay drops the torn tail.
    pub fn append(&mut self, mission: &MissionName, records: &[Record]) -> std::io::Result<()> {
        let path = self.path(mission);
        let (file, len) = match self.files.entry(mission.clone()) {
            std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::btree_map::Entry::Vacant(e) => {
                let f = OpenOptions::new().create(true).append(true).open(&path)?;
                let len = f.metadata()?.len();
                e.insert((f, len))
            }
        };
        let mut buf = Vec::new();
        for r in records {
            let json = serde_json::to_vec(r).expect("records serialize");
            write!(buf, "{:08x} ", crc32fast::hash(&json))?;
            buf.extend_from_slice(&json);
            buf.push(b'\n');
        }
        match file.write_all(&buf).and_then(|()| file.sync_data()) {
            Ok(()) => {
                *len += buf.len() as u64;
                Ok(())
            }
            Err(e) => {
                if file.set_len(*len).and_then(|()| file.sync_data()).is_err() {
                    self.files.remove(mission);
                }
                Err(e)
            }
        }
    }
}

/// Where a mission's journal lives in `dir`.
pub fn file_of(dir: &Path, mission: &MissionName) -> PathBuf {
    dir.join(format!("{mission}.journal"))
}

impl Record {
    pub fn at_unix_ms(&self) -> u64 {
        match self {
            Record::Utterance { at_unix_ms, .. } | Record::Commit { at_unix_ms, .. } | Record::Untagged { at_unix_ms, .. } => *at_unix_ms,
        }
    }
}

/// Reads a mission's journal in `dir` without changing it (a torn tail is reported, not cut
/// off): for looking at a journal a daemon may be writing. `None` if there is none.
pub fn read(dir: &Path, mission: &MissionName) -> std::io::Result<Option<Replayed>> {
    let path = file_of(dir, mission);
    if !path.exists() {
        return Ok(None);
    }
    let (records, good_end) = read_records(&path)?;
    let len = std::fs::metadata(&path)?.len();
    Ok(Some(Replayed { records, dropped_bytes: len.saturating_sub(good_end) }))
}

/// The intact records of a journal file, and the length of the intact prefix.
fn read_records(path: &Path) -> std::io::Result<(Vec<Record>, u64)> {
    let mut reader = BufReader::new(File::open(path)?);
    let mut records = Vec::new();
    let mut good_end = 0u64;
    let mut line = Vec::new();
    loop {
        line.clear();
        let n = reader.read_until(b'\n', &mut line)?;
        if n == 0 {
            break;
        }
        match parse_line(&line) {
            Some(r) => {
                records.push(r);
                good_end += n as u64;
            }
            None => break,
        }
    }
    Ok((records, good_end))
}

fn replay_file(path: &Path) -> std::io::Result<Replayed> {
    let (records, good_end) = read_records(path)?;
    let len = std::fs::metadata(path)?.len();
    let dropped = len - good_end;
    if dropped > 0 {
        let f = OpenOptions::new().write(true).open(path)?;
        f.set_len(good_end)?;
        let mut f = f;
        f.seek(SeekFrom::End(0))?;
        f.sync_all()?;
    }
    Ok(Replayed { records, dropped_bytes: dropped })
}

/// A complete, intact line, or `None`.
fn parse_line(line: &[u8]) -> Option<Record> {
    let body = line.strip_suffix(b"\n")?;
    let (crc, json) = (body.get(..8)?, body.get(9..)?);
    if body.get(8) != Some(&b' ') {
        return None;
    }
    let crc = u32::from_str_radix(std::str::from_utf8(crc).ok()?, 16).ok()?;
    if crc32fast::hash(json) != crc {
        return None;
    }
    serde_json::from_slice(json).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn utt(seq: u64, text: &str) -> Record {
        Record::Utterance { seq, id: Some(format!("u{seq}")), label: None, speaker: None, utterance: text.parse().unwrap(), at_unix_ms: 1, act: None, chat: None, correction: false }
    }

    #[test]
    fn appended_records_replay_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let m = MissionName::new("alpha").unwrap();
        let mut j = Journal::open(dir.path()).unwrap();
        j.append(&m, &[utt(1, "({ST(rr,B)})"), utt(2, "({ST(rm,B)})")]).unwrap();
        j.append(&m, &[utt(3, "({ST(br,G)})")]).unwrap();
        let r = Journal::open(dir.path()).unwrap().replay_mission(&m).unwrap().unwrap();
        assert_eq!(r.records, vec![utt(1, "({ST(rr,B)})"), utt(2, "({ST(rm,B)})"), utt(3, "({ST(br,G)})")]);
        assert_eq!(r.dropped_bytes, 0);
    }

    #[test]
    fn a_torn_last_record_is_dropped_and_nothing_before_it() {
        let dir = tempfile::tempdir().unwrap();
        let m = MissionName::new("alpha").unwrap();
        let mut j = Journal::open(dir.path()).unwrap();
        j.append(&m, &[utt(1, "({ST(rr,B)})"), utt(2, "({ST(rm,B)})")]).unwrap();
        let path = dir.path().join("alpha.journal");
        let good = std::fs::metadata(&path).unwrap().len();
        // A crash halfway through the third record.
        let mut f = OpenOptions::new().append(true).open(&path).unwrap();
        f.write_all(b"1234abcd {\"kind\":\"utterance\",\"seq\":3,\"utter").unwrap();
        drop(f);
        let r = Journal::open(dir.path()).unwrap().replay_mission(&m).unwrap().unwrap();
        assert_eq!(r.records.len(), 2);
        assert!(r.dropped_bytes > 0);
        assert_eq!(std::fs::metadata(&path).unwrap().len(), good, "truncated back to the last good record");
        // A flipped byte is caught by the CRC.
        let mut bytes = std::fs::read(&path).unwrap();
        let last = bytes.len() - 3;
        bytes[last] ^= 1;
        std::fs::write(&path, &bytes).unwrap();
        let r = Journal::open(dir.path()).unwrap().replay_mission(&m).unwrap().unwrap();
        assert_eq!(r.records.len(), 1);
    }
}
