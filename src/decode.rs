//! The one decode path (architecture.md): bytes → framer → typed messages → (later) compass re-assembly
//! → records. `packmap decode`, `packmap replay` and the recording daemon all call [`Decoder`]; none keeps
//! a copy of this logic.
//!
//! Sans-IO like the drivers: the caller pushes each block it read ([`Decoder::push`]) and drains
//! [`Decoder::next_item`] until `None`, then pushes the next block. A zero-length block means the link
//! was lost (a read returned nothing, the port closed): whatever candidate was pending becomes unknown
//! bytes and framing starts afresh with the next block (novatel.md §1.11 rule 2). The running
//! [`Summary`] is the accounting of novatel.md §1.11 rule 5 and the `--json` output of cli.md.

use std::collections::BTreeMap;

use packmap_drivers::novatel::error::DecodeError;
use packmap_drivers::novatel::frame::{Event, Frame, Response, Span};
use packmap_drivers::novatel::framer::Framer;
use packmap_drivers::novatel::message::{self, Message};
use packmap_drivers::novatel::names::MessageName;
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

/// One item of the decoded stream. Every input byte belongs to exactly one item.
#[derive(Debug)]
pub enum Item<'a> {
    /// A check-passed frame and its typed message.
    Message {
        frame: Frame<'a>,
        message: Message<'a>,
    },
    /// A check-passed frame whose typed decoding failed (counted in `decode_errors`).
    Undecodable {
        frame: Frame<'a>,
        error: DecodeError,
    },
    /// A command response (`<OK`, `<ERROR:…`, `…R` ASCII, binary with the response bit).
    Response(Response<'a>),
    /// A port prompt (`[COM1]`, `Com1>`); counted as unknown bytes.
    Prompt(Span<'a>),
    /// Bytes that belong to no frame, response or prompt.
    Unknown(Span<'a>),
}

impl Item<'_> {
    /// Stream offset of the item's first byte.
    #[must_use]
    pub(crate) fn offset(&self) -> u64 {
        match self {
            Item::Message { frame, .. } | Item::Undecodable { frame, .. } => frame.offset,
            Item::Response(response) => response.offset,
            Item::Prompt(span) | Item::Unknown(span) => span.offset,
        }
    }

    /// The item's bytes, exactly as they arrived.
    #[must_use]
    pub(crate) fn bytes(&self) -> &[u8] {
        match self {
            Item::Message { frame, .. } | Item::Undecodable { frame, .. } => frame.bytes,
            Item::Response(response) => response.bytes,
            Item::Prompt(span) | Item::Unknown(span) => span.bytes,
        }
    }
}

/// The decode path's state: the framer and the running counts.
#[derive(Debug, Default)]
pub struct Decoder {
    framer: Framer,
    tally: Tally,
}

impl Decoder {
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds one block as read from the port or file. An empty block marks a link loss: the pending
    /// candidate is decided as at end of input and the following bytes are framed afresh.
    pub fn push(&mut self, block: &[u8]) {
        if block.is_empty() {
            self.framer.finish();
        } else {
            self.framer.push(block);
        }
    }

    /// Marks the end of input: a candidate still incomplete is unknown (novatel.md §1.11 rule 2).
    pub fn finish(&mut self) {
        self.framer.finish();
    }

    /// The next decoded item, or `None` when the pushed bytes are used up.
    pub fn next_item(&mut self) -> Option<Item<'_>> {
        let Decoder { framer, tally } = self;
        let item = match framer.next_event()? {
            Event::Frame(frame) => match message::decode(&frame) {
                Ok(message) => Item::Message { frame, message },
                Err(error) => Item::Undecodable { frame, error },
            },
            Event::Response(response) => Item::Response(response),
            Event::Prompt(span) => Item::Prompt(span),
            Event::Unknown(span) => Item::Unknown(span),
        };
        tally.count(&item);
        Some(item)
    }

    /// The counts so far.
    #[must_use]
    pub fn summary(&self) -> Summary {
        self.tally.summary(self.framer.crc_errors())
    }
}

/// Running counts, kept cheap per item (no allocation or string hashing for table names).
#[derive(Debug, Default)]
struct Tally {
    bytes: u64,
    frames: u64,
    unknown_bytes: u64,
    responses: u64,
    decode_errors: u64,
    /// Names from the static table; few distinct, so a linear scan beats hashing.
    by_table_name: Vec<(&'static str, u64)>,
    /// Names carried as text (ASCII, NMEA frames) and `#<id>` for unnamed IDs, by display form.
    by_other_name: BTreeMap<String, u64>,
}

impl Tally {
    fn count(&mut self, item: &Item<'_>) {
        self.bytes += item.bytes().len() as u64;
        match item {
            Item::Message { message, .. } => {
                self.frames += 1;
                self.count_name(message.display_name());
            }
            Item::Undecodable { .. } => {
                self.frames += 1;
                self.decode_errors += 1;
            }
            Item::Response(_) => self.responses += 1,
            // cli.md: prompts count as unknown bytes.
            Item::Prompt(span) | Item::Unknown(span) => {
                self.unknown_bytes += span.bytes.len() as u64
            }
        }
    }

    fn count_name(&mut self, name: MessageName<'_>) {
        match name {
            MessageName::Known(name) => match self
                .by_table_name
                .iter_mut()
                .find(|(known, _)| *known == name)
            {
                Some((_, count)) => *count += 1,
                None => self.by_table_name.push((name, 1)),
            },
            MessageName::Text(text) => match self.by_other_name.get_mut(text) {
                Some(count) => *count += 1,
                None => {
                    self.by_other_name.insert(text.to_owned(), 1);
                }
            },
            MessageName::Id(_) => *self.by_other_name.entry(name.to_string()).or_default() += 1,
        }
    }

    fn summary(&self, crc_errors: u64) -> Summary {
        let mut merged: BTreeMap<String, u64> = self.by_other_name.clone();
        for (name, count) in &self.by_table_name {
            *merged.entry((*name).to_owned()).or_default() += count;
        }
        let mut by_message: Vec<(String, u64)> = merged.into_iter().collect();
        by_message.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        Summary {
            bytes: self.bytes,
            frames: self.frames,
            crc_errors,
            unknown_bytes: self.unknown_bytes,
            responses: self.responses,
            decode_errors: self.decode_errors,
            by_message: ByMessage(by_message),
        }
    }
}

/// What a decoded stream contained: the `packmap decode --json` object of cli.md. Invariant (novatel.md
/// §1.11 rule 5): `bytes` = frame bytes + response bytes + `unknown_bytes`, and
/// `frames` = Σ `by_message` + `decode_errors`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Summary {
    /// Bytes accounted for (all bytes pushed, once the input is finished and drained).
    pub(crate) bytes: u64,
    /// Frames whose CRC or checksum passed, any format (responses excluded).
    pub(crate) frames: u64,
    /// Complete, plausible candidates whose check failed (novatel.md §1.11 rule 3).
    pub(crate) crc_errors: u64,
    /// Bytes in no frame or response, prompts included.
    pub(crate) unknown_bytes: u64,
    /// Command responses in any form.
    pub(crate) responses: u64,
    /// Check-passed frames the typed decoder rejected (counted in `frames`, not in `by_message`).
    pub(crate) decode_errors: u64,
    /// Frames per message name (no format suffix; OEM3 names; `#<id>` for unnamed IDs), most frequent
    /// first.
    pub by_message: ByMessage,
}

/// Message counts in display order; serialised as a JSON object.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ByMessage(pub(crate) Vec<(String, u64)>);

impl ByMessage {
    /// The count for one name (0 if absent).
    #[must_use]
    pub fn get(&self, name: &str) -> u64 {
        self.0
            .iter()
            .find(|(n, _)| n == name)
            .map_or(0, |(_, count)| *count)
    }
}

impl Serialize for ByMessage {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, count) in &self.0 {
            map.serialize_entry(name, count)?;
        }
        map.end()
    }
}

impl std::fmt::Display for Summary {
    /// The human-readable summary of `packmap decode` without `--json`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "bytes          {}", self.bytes)?;
        writeln!(f, "frames         {}", self.frames)?;
        writeln!(f, "responses      {}", self.responses)?;
        writeln!(f, "unknown bytes  {}", self.unknown_bytes)?;
        writeln!(f, "crc errors     {}", self.crc_errors)?;
        writeln!(f, "decode errors  {}", self.decode_errors)?;
        if !self.by_message.0.is_empty() {
            writeln!(f, "by message:")?;
            let width = self
                .by_message
                .0
                .iter()
                .map(|(name, _)| name.len())
                .max()
                .unwrap_or(0);
            for (name, count) in &self.by_message.0 {
                writeln!(f, "  {name:<width$}  {count}")?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode_all(blocks: &[&[u8]]) -> (Summary, Vec<(u64, usize)>) {
        let mut decoder = Decoder::new();
        let mut items = Vec::new();
        for block in blocks {
            decoder.push(block);
            while let Some(item) = decoder.next_item() {
                items.push((item.offset(), item.bytes().len()));
            }
        }
        decoder.finish();
        while let Some(item) = decoder.next_item() {
            items.push((item.offset(), item.bytes().len()));
        }
        (decoder.summary(), items)
    }

    const TIME_LINE: &[u8] = b"#TIMEA,COM2,0,81.0,FINESTEERING,2070,241084.000,02004020,9924,32768;VALID,1.080863209e-09,1.134029041e-09,-18.00000000241,2019,9,10,18,57,46000,VALID*10b75ca5\r\n";

    #[test]
    fn counts_add_up_and_names_merge_across_formats() {
        let (summary, items) = decode_all(&[b"\r\n<OK\r\n[COM1]\r\n", TIME_LINE, b"junk"]);
        assert_eq!(summary.frames, 1);
        assert_eq!(summary.responses, 1);
        assert_eq!(summary.unknown_bytes, 2 + 8 + 4);
        assert_eq!(summary.bytes, (2 + 5 + 8 + TIME_LINE.len() + 4) as u64);
        assert_eq!(summary.by_message.get("TIME"), 1);
        assert_eq!(
            items.iter().map(|(_, len)| *len as u64).sum::<u64>(),
            summary.bytes
        );
    }

    #[test]
    fn an_empty_block_is_a_link_loss() {
        // The first half of a line, a link loss, then the whole line: the half is unknown.
        let half = &TIME_LINE[..40];
        let (summary, items) = decode_all(&[half, b"", TIME_LINE]);
        assert_eq!(summary.frames, 1);
        assert_eq!(summary.unknown_bytes, 40);
        assert_eq!(items, [(0, 40), (40, TIME_LINE.len())]);
    }

    #[test]
    fn json_has_the_cli_fields_in_order() {
        let (summary, _) = decode_all(&[TIME_LINE]);
        let json = serde_json::to_string(&summary).unwrap();
        assert_eq!(
            json,
            format!(
                r#"{{"bytes":{},"frames":1,"crc_errors":0,"unknown_bytes":0,"responses":0,"decode_errors":0,"by_message":{{"TIME":1}}}}"#,
                TIME_LINE.len()
            )
        );
    }
}
