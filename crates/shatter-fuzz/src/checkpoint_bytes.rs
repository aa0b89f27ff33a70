//! Generated checkpoint files: random bytes, and real checkpoint payloads
//! (of a tiny impact and a tiny bend bar) with bytes flipped, cut, inserted
//! or overwritten by huge length prefixes, framed or not, with edited headers.

use std::sync::Arc;

use glam::DVec3;
use proptest::prelude::*;
use proptest::sample::Index;
use shatter_2d::bending::Bend;
use shatter_2d::config::BendConfig;
use shatter_3d::config::ImpactConfig;
use shatter_3d::impact::Impact;
use shatter_3d::packing::Packing;
use shatter_io::checkpoint::{encode, frame};
use shatter_io::config::load;

/// Valid payloads to start from.
pub struct Payloads {
    /// An `Impact` of four bonded spheres.
    pub impact: Vec<u8>,
    /// A bend bar of 20 × 2 cells.
    pub bend: Vec<u8>,
    /// The layout of the driver's impact checkpoint: the record's head, the
    /// driver's cadence and table lengths, then an `ImpactRun`.
    pub saved_impact: Vec<u8>,
    /// The same for a bend run.
    pub saved_bend: Vec<u8>,
}

/// The head of the driver's record as postcard writes it: experiment,
/// version, commit, config text, cadence, table lengths (docs/architecture.md,
/// "Checkpoints"). A change of the record only makes these inputs less deep.
fn saved_head(experiment: &str, tables: usize) -> Vec<u8> {
    let cadence = (
        1usize,
        0u64,
        u64::MAX,
        vec![vec![(0.0f64, "vtk/x.vtu".to_string())]],
        0.0f64,
        0.0f64,
        0.0f64,
    );
    encode(&(
        experiment,
        env!("CARGO_PKG_VERSION"),
        "unknown",
        "seed = 1\n",
        cadence,
        vec![0u64; tables],
    ))
}

impl Payloads {
    /// Builds the tiny samples (milliseconds).
    ///
    /// # Panics
    /// If the default configs with the small overrides below do not load.
    pub fn build() -> Arc<Payloads> {
        let impact_cfg: ImpactConfig = load(
            &shatter::impact_run::SOURCE,
            None,
            &["sample.radius=1e-3".to_string()],
            None,
        )
        .expect("the impact config loads");
        let r = 2.5e-4;
        let packing = Packing {
            positions: vec![
                DVec3::new(0.0, 0.0, 0.0),
                DVec3::new(2.0 * r, 0.0, 0.0),
                DVec3::new(r, 1.7 * r, 0.0),
                DVec3::new(r, 0.6 * r, 1.6 * r),
            ],
            radii: vec![r; 4],
        };
        let bonds = [(0, 1), (0, 2), (1, 2), (0, 3), (1, 3), (2, 3)];
        let impact = encode(&Impact::new(&impact_cfg, packing, &bonds));
        let sets: Vec<String> = [
            "bar.length_cells=20",
            "bar.depth_cells=2",
            "plates.side_cells=2",
            "plates.support_inset_cells=3",
        ]
        .map(String::from)
        .to_vec();
        let bend_cfg: BendConfig =
            load(&shatter::bend_run::SOURCE, None, &sets, None).expect("the bend config loads");
        let bend_bar = Bend::new(&bend_cfg).expect("the small bar builds");
        let bend = encode(&bend_bar);
        // `ImpactRun` is the impact and three cadences; `BendRun` the bar,
        // its config, the beams' midpoints and a cadence.
        let impact_run = [impact.clone(), encode(&(10u64, 100u64, 1000u64))].concat();
        let bend_run = [
            bend.clone(),
            encode(&(&bend_cfg, vec![[0.5f64, 0.25f64]; 3], 100u64)),
        ]
        .concat();
        Arc::new(Payloads {
            saved_impact: [saved_head("impact", 6), impact_run].concat(),
            saved_bend: [saved_head("bend", 5), bend_run].concat(),
            impact,
            bend,
        })
    }
}

/// What a generated checkpoint starts from.
#[derive(Clone, Debug)]
pub enum Start {
    /// These bytes.
    Random(Vec<u8>),
    /// A postcard string, then these bytes (the head the driver reads first).
    Named(String, Vec<u8>),
    Impact,
    Bend,
    SavedImpact,
    SavedBend,
}

/// One change of a byte string, at a position.
#[derive(Clone, Debug)]
pub enum ByteEdit {
    /// XORs a byte with a non-zero mask.
    Flip(Index, u8),
    /// Inserts bytes.
    Insert(Index, Vec<u8>),
    /// Removes up to n bytes.
    Delete(Index, u8),
    /// Cuts the bytes there.
    Truncate(Index),
    /// Overwrites with a varint of a huge length (u32::MAX, u64::MAX, an
    /// overlong encoding, 2^28 − 1).
    HugeLength(Index, u8),
}

const HUGE_LENGTHS: [&[u8]; 4] = [
    &[0xFF, 0xFF, 0xFF, 0xFF, 0x0F],
    &[0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01],
    &[
        0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x01,
    ],
    &[0xFF, 0xFF, 0xFF, 0x7F],
];

fn byte_edit() -> BoxedStrategy<ByteEdit> {
    prop_oneof![
        4 => (any::<Index>(), 1u8..).prop_map(|(i, m)| ByteEdit::Flip(i, m)),
        2 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..9))
            .prop_map(|(i, b)| ByteEdit::Insert(i, b)),
        2 => (any::<Index>(), 1u8..32).prop_map(|(i, n)| ByteEdit::Delete(i, n)),
        1 => any::<Index>().prop_map(ByteEdit::Truncate),
        3 => (any::<Index>(), 0u8..4).prop_map(|(i, k)| ByteEdit::HugeLength(i, k)),
    ]
    .boxed()
}

/// `bytes` with `edits` applied in order.
pub fn apply_byte_edits(mut bytes: Vec<u8>, edits: &[ByteEdit]) -> Vec<u8> {
    for edit in edits {
        let at = |i: &Index, len: usize| i.index(len + 1);
        match edit {
            ByteEdit::Flip(i, mask) => {
                if !bytes.is_empty() {
                    let k = i.index(bytes.len());
                    bytes[k] ^= mask;
                }
            }
            ByteEdit::Insert(i, b) => {
                let k = at(i, bytes.len());
                bytes.splice(k..k, b.iter().copied());
            }
            ByteEdit::Delete(i, n) => {
                let k = at(i, bytes.len());
                let end = (k + usize::from(*n)).min(bytes.len());
                bytes.drain(k..end);
            }
            ByteEdit::Truncate(i) => bytes.truncate(at(i, bytes.len())),
            ByteEdit::HugeLength(i, which) => {
                let huge = HUGE_LENGTHS[usize::from(*which) % HUGE_LENGTHS.len()];
                let k = at(i, bytes.len());
                let end = (k + huge.len()).min(bytes.len());
                bytes.splice(k..end, huge.iter().copied());
            }
        }
    }
    bytes
}

/// A change of the 56-byte header of a framed checkpoint.
#[derive(Clone, Debug)]
pub enum HeaderEdit {
    /// The format version (offset 8).
    Version(u32),
    /// The payload length (offset 16).
    Length(u64),
}

/// Where the generated checkpoint goes.
#[derive(Clone, Debug)]
pub enum Store {
    /// Read from memory only (`unframe` and the decoders).
    Memory,
    /// Written as `checkpoint.bin` of a run directory and read as `shatter
    /// resume` reads it, optionally with these random bytes as
    /// `checkpoint.prev.bin`.
    RunDir(Option<Vec<u8>>),
}

/// One generated checkpoint.
#[derive(Clone, Debug)]
pub struct CheckpointCase {
    pub start: Start,
    /// Edits of the payload, before it is framed (so that the checksum holds).
    pub payload_edits: Vec<ByteEdit>,
    /// Whether the payload is framed at all.
    pub framed: bool,
    pub header: Option<HeaderEdit>,
    /// Edits of the framed bytes (the checksum mostly fails).
    pub frame_edits: Vec<ByteEdit>,
    pub store: Store,
}

impl CheckpointCase {
    /// The payload after the payload edits.
    pub fn payload(&self, payloads: &Payloads) -> Vec<u8> {
        let start = match &self.start {
            Start::Random(bytes) => bytes.clone(),
            Start::Named(name, rest) => [encode(name), rest.clone()].concat(),
            Start::Impact => payloads.impact.clone(),
            Start::Bend => payloads.bend.clone(),
            Start::SavedImpact => payloads.saved_impact.clone(),
            Start::SavedBend => payloads.saved_bend.clone(),
        };
        apply_byte_edits(start, &self.payload_edits)
    }

    /// The bytes of the file.
    pub fn file(&self, payload: &[u8]) -> Vec<u8> {
        if !self.framed {
            return payload.to_vec();
        }
        let mut bytes = frame(payload);
        match self.header {
            Some(HeaderEdit::Version(v)) => bytes[8..12].copy_from_slice(&v.to_le_bytes()),
            Some(HeaderEdit::Length(n)) => bytes[16..24].copy_from_slice(&n.to_le_bytes()),
            None => {}
        }
        apply_byte_edits(bytes, &self.frame_edits)
    }
}

/// A generated checkpoint.
pub fn checkpoint_case() -> BoxedStrategy<CheckpointCase> {
    let random = prop::collection::vec(any::<u8>(), 0..96);
    let start = prop_oneof![
        2 => random.clone().prop_map(Start::Random),
        2 => (
            prop_oneof![
                Just("impact".to_string()),
                Just("bend".to_string()),
                "\\PC{0,8}"
            ],
            random.clone()
        )
            .prop_map(|(name, rest)| Start::Named(name, rest)),
        2 => Just(Start::Impact),
        2 => Just(Start::Bend),
        2 => Just(Start::SavedImpact),
        2 => Just(Start::SavedBend),
    ];
    let header = prop_oneof![
        6 => Just(None),
        1 => any::<u32>().prop_map(|v| Some(HeaderEdit::Version(v))),
        1 => any::<u64>().prop_map(|n| Some(HeaderEdit::Length(n))),
    ];
    let frame_edits = prop_oneof![
        3 => Just(Vec::new()),
        1 => prop::collection::vec(byte_edit(), 1..3),
    ];
    let store = prop_oneof![
        3 => Just(Store::Memory),
        1 => prop_oneof![Just(None), random.prop_map(Some)].prop_map(Store::RunDir),
    ];
    (
        start,
        prop::collection::vec(byte_edit(), 0..4),
        prop::bool::weighted(0.8),
        header,
        frame_edits,
        store,
    )
        .prop_map(
            |(start, payload_edits, framed, header, frame_edits, store)| CheckpointCase {
                start,
                payload_edits,
                framed,
                header,
                frame_edits,
                store,
            },
        )
        .boxed()
}
