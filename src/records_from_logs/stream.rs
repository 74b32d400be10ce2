//! The one "push bytes → records" step: receiver bytes through the decode path (`decode.rs`), each
//! typed message into the record builder. The daemon's pipeline, `replay`, `packmap decode` and the
//! calibration's raw reader all run this, so a recorded stream decodes the same everywhere.

use crate::decode::{Decoder, Item, Summary};
use crate::record::Record;

use super::{RecordBuilder, RecordsConfig};
use packmap_drivers::attitude::config::PortConfigError;

/// A decoder and a record builder, fed together.
pub(crate) struct RecordStream {
    decoder: Decoder,
    builder: RecordBuilder,
}

impl RecordStream {
    pub(crate) fn new(config: RecordsConfig) -> Result<RecordStream, PortConfigError> {
        Ok(RecordStream {
            decoder: Decoder::new(),
            builder: RecordBuilder::new(config)?,
        })
    }

    /// Push one block read at `host_ns`; the records it completes are appended to `records`. An
    /// empty block means the link was lost: the framer flushes and the builder ends what it holds
    /// open (recording.md §2.3).
    pub(crate) fn push(&mut self, bytes: &[u8], host_ns: u64, records: &mut Vec<Record>) {
        let _ = self.push_with(bytes, host_ns, records, |_, _| {
            Ok::<(), std::convert::Infallible>(())
        });
    }

    /// [`push`](Self::push), with `on_item` called after each decoded item with the records it
    /// produced so far (for callers that also show the items, or answer receiver replies).
    pub(crate) fn push_with<E>(
        &mut self,
        bytes: &[u8],
        host_ns: u64,
        records: &mut Vec<Record>,
        on_item: impl FnMut(&Item<'_>, &mut Vec<Record>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.decoder.push(bytes);
        self.drain(host_ns, records, on_item)?;
        if bytes.is_empty() {
            self.builder.link_lost(host_ns, records);
        }
        Ok(())
    }

    /// End of input: the framer's tail is decoded and the records the builder holds back released.
    pub(crate) fn finish(&mut self, host_ns: u64, records: &mut Vec<Record>) {
        let _ = self.finish_with(host_ns, records, |_, _| {
            Ok::<(), std::convert::Infallible>(())
        });
    }

    /// [`finish`](Self::finish) with the per-item call of [`push_with`](Self::push_with).
    pub(crate) fn finish_with<E>(
        &mut self,
        host_ns: u64,
        records: &mut Vec<Record>,
        on_item: impl FnMut(&Item<'_>, &mut Vec<Record>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.decoder.finish();
        self.drain(host_ns, records, on_item)?;
        self.builder.finish(host_ns, records);
        Ok(())
    }

    fn drain<E>(
        &mut self,
        host_ns: u64,
        records: &mut Vec<Record>,
        mut on_item: impl FnMut(&Item<'_>, &mut Vec<Record>) -> Result<(), E>,
    ) -> Result<(), E> {
        let RecordStream { decoder, builder } = self;
        while let Some(item) = decoder.next_item() {
            if let Item::Message { message, .. } = &item {
                builder.push(message, host_ns, records);
            }
            on_item(&item, records)?;
        }
        Ok(())
    }

    /// A fresh framer, for bytes that follow a gap this one did not see; the builder's state (mark
    /// numbers, leap seconds) carries on.
    pub(crate) fn restart_decoder(&mut self) {
        self.decoder = Decoder::new();
    }

    /// The decode counts so far.
    pub(crate) fn summary(&self) -> Summary {
        self.decoder.summary()
    }

    pub(crate) fn builder(&self) -> &RecordBuilder {
        &self.builder
    }
}
