//! The event-sequence algorithms of the three-point-bending experiment
//! (docs/experiments.md A3–A6), as pure functions of the break events and the
//! ordered weak interface: bursts with their spatial filter and waiting times,
//! the crack tip and the fracture process zone (FPZ), the classification of each
//! break as a crack-tip jump, a nucleation or a break inside the FPZ, and the
//! damage and stress profiles ahead of the tip. Nothing here reads files
//! ([`crate::bend_input`] does) or averages over runs ([`crate::bend`] does).
//!
//! # Definitions
//! - **Interface order**: the breakable beams sorted by the height y at which
//!   they cross the mid-line, measured from the bottom (tensile) edge; ties by
//!   beam index (as `shatter bend` sorts them). A beam's *position* is its rank
//!   in that order.
//! - **Crack tip**: the first intact beam of the order (its height; the bar's
//!   depth L_c once every beam is broken).
//! - **FPZ**: from the tip to the highest broken beam above it; *empty* when no
//!   beam above the tip is broken. The **end of the FPZ** is that highest broken
//!   beam, and the tip itself when the FPZ is empty, so that the nucleation
//!   length of a break ahead of an empty FPZ is its distance from the tip.
//! - **Classes** of a break at position p, judged on the state just before it
//!   (breaks of one time step in the order of `breaks.csv`):
//!   - *crack-tip jump* if p is the tip: l_CTJ = new tip height − old tip height;
//!   - *nucleation* if p lies above the end of the FPZ: l_nucl = y_p − y(end of
//!     FPZ);
//!   - *inside the FPZ* otherwise (between the tip and the end of the FPZ).
//! - **Bursts** (A3): consecutive breaks closer in time than t_corr form one
//!   burst, measured in time steps so that the comparison is exact
//!   (Δstep < t_corr/dt joins; a gap of exactly t_corr splits, "closer than").
//!   Size Δ = number of breaks; duration = time of the last break − time of the
//!   first; h = Σ |y_k − y_(k+1)| over consecutive breaks of the burst; a burst
//!   with h/Δ > 2 l_p is a coincidence of unrelated breaks and is dropped.
//! - **Waiting times**: by default ([`WaitingTimes::BeforeFilter`]) T is the
//!   quiet time from the end of a burst to the start of the next *detected*
//!   burst, computed before the spatial filter: a dropped burst is still activity
//!   on the interface, so it ends the quiet period. Every burst but the last has
//!   a T, dropped bursts included (P(T) is a distribution of quiet periods, not
//!   of bursts). [`WaitingTimes::AfterFilter`] measures between kept bursts only
//!   and gives dropped bursts none.

use std::ops::Range;

use serde::Serialize;

/// One break of an interface beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InterfaceBreak {
    /// Time step of the break.
    pub step: u64,
    /// Time of the break (s).
    pub time: f64,
    /// Beam index.
    pub beam: u32,
    /// Height y at which the beam crosses the interface, above the bottom edge (m).
    pub height: f64,
}

// ---------------------------------------------------------------- bursts (A3)

/// How waiting times treat the bursts dropped by the spatial filter (see the
/// module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WaitingTimes {
    /// Between consecutive detected bursts, before the filter (default).
    #[default]
    BeforeFilter,
    /// Between consecutive kept bursts; dropped bursts have none.
    AfterFilter,
}

impl WaitingTimes {
    /// Name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            WaitingTimes::BeforeFilter => "before_filter",
            WaitingTimes::AfterFilter => "after_filter",
        }
    }
}

/// Settings of [`detect_bursts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BurstOptions {
    /// t_corr in time steps: breaks whose steps differ by less join a burst.
    pub t_corr_steps: f64,
    /// Largest h/Δ of a kept burst (m); docs/experiments.md A3: 2 l_p.
    pub max_spread_per_break: f64,
    /// Waiting times before or after the filter.
    pub waiting: WaitingTimes,
}

/// One burst of breaks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Burst {
    /// Index of its first break in the event sequence.
    pub first: usize,
    /// Size Δ: number of breaks.
    pub size: usize,
    /// Step of the first break.
    pub first_step: u64,
    /// Step of the last break.
    pub last_step: u64,
    /// Time of the first break (s).
    pub start: f64,
    /// Time of the last break (s).
    pub end: f64,
    /// end − start (s).
    pub duration: f64,
    /// last_step − first_step.
    pub duration_steps: u64,
    /// h = Σ |y_k − y_(k+1)| over its consecutive breaks (m).
    pub spread: f64,
    /// Whether it passed the spatial filter h/Δ ≤ max_spread_per_break.
    pub kept: bool,
    /// Quiet time to the start of the next burst (s); NaN where none.
    pub waiting_time: f64,
    /// The same in time steps; `None` where none.
    pub waiting_steps: Option<u64>,
}

/// Index ranges of the bursts of a sequence of break steps (ascending): breaks
/// k and k+1 belong to one burst iff step_(k+1) − step_k < `t_corr_steps`.
pub fn burst_ranges(steps: &[u64], t_corr_steps: f64) -> Vec<Range<usize>> {
    let mut out: Vec<Range<usize>> = Vec::new();
    for (k, &s) in steps.iter().enumerate() {
        match out.last_mut() {
            Some(r) if ((s - steps[k - 1]) as f64) < t_corr_steps => r.end = k + 1,
            _ => out.push(k..k + 1),
        }
    }
    out
}

/// The bursts of `breaks` (in time order) with their sizes, durations, spatial
/// spread, the spatial filter and the waiting times (module documentation).
pub fn detect_bursts(breaks: &[InterfaceBreak], options: &BurstOptions) -> Vec<Burst> {
    let steps: Vec<u64> = breaks.iter().map(|b| b.step).collect();
    let mut bursts: Vec<Burst> = burst_ranges(&steps, options.t_corr_steps)
        .into_iter()
        .map(|r| {
            let own = &breaks[r.clone()];
            let (first, last) = (own[0], own[own.len() - 1]);
            // fold from +0.0: `sum` of no terms is −0.0 and would print so.
            let spread = own
                .windows(2)
                .map(|w| (w[0].height - w[1].height).abs())
                .fold(0.0, |h, d| h + d);
            Burst {
                first: r.start,
                size: own.len(),
                first_step: first.step,
                last_step: last.step,
                start: first.time,
                end: last.time,
                duration: last.time - first.time,
                duration_steps: last.step - first.step,
                spread,
                kept: spread / own.len() as f64 <= options.max_spread_per_break,
                waiting_time: f64::NAN,
                waiting_steps: None,
            }
        })
        .collect();
    let counted: Vec<usize> = match options.waiting {
        WaitingTimes::BeforeFilter => (0..bursts.len()).collect(),
        WaitingTimes::AfterFilter => (0..bursts.len()).filter(|&i| bursts[i].kept).collect(),
    };
    for w in counted.windows(2) {
        let next = bursts[w[1]];
        let this = &mut bursts[w[0]];
        this.waiting_time = next.start - this.end;
        this.waiting_steps = Some(next.first_step - this.last_step);
    }
    bursts
}

// ---------------------------------------------------------------- crack tip and FPZ (A4)

/// What a break did to the crack (module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BreakClass {
    /// The tip beam broke.
    TipJump,
    /// A beam above the end of the FPZ broke.
    Nucleation,
    /// A beam between the tip and the end of the FPZ broke.
    InsideFpz,
}

impl BreakClass {
    /// Name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            BreakClass::TipJump => "tip_jump",
            BreakClass::Nucleation => "nucleation",
            BreakClass::InsideFpz => "inside_fpz",
        }
    }
}

/// One break, classified.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassifiedBreak {
    /// Position of the broken beam in the interface order.
    pub position: usize,
    /// Its class.
    pub class: BreakClass,
    /// l_CTJ for a tip jump, l_nucl for a nucleation (m); NaN inside the FPZ.
    pub length: f64,
    /// Tip height before the break (m).
    pub tip_before: f64,
    /// Height of the end of the FPZ before the break (m).
    pub fpz_end_before: f64,
    /// Tip height after the break (m).
    pub tip_after: f64,
    /// FPZ length after the break: end of the FPZ − tip (m; 0 when empty).
    pub fpz_length_after: f64,
}

/// Why a break could not be applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrackError {
    /// The position is not in the interface.
    UnknownPosition(usize),
    /// The beam was broken already.
    BrokenTwice(usize),
}

impl std::fmt::Display for CrackError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CrackError::UnknownPosition(p) => {
                write!(f, "interface position {p} does not exist")
            }
            CrackError::BrokenTwice(p) => {
                write!(f, "the beam at interface position {p} breaks a second time")
            }
        }
    }
}

/// The broken and intact beams of the interface, with the crack tip and the
/// FPZ (module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct CrackState {
    heights: Vec<f64>,
    broken: Vec<bool>,
    depth: f64,
    tip: usize,
    /// Highest broken position, if any.
    highest_broken: Option<usize>,
}

impl CrackState {
    /// An intact interface of beams at `heights` (ascending, m) in a bar of
    /// depth `depth` (m).
    pub fn new(heights: Vec<f64>, depth: f64) -> CrackState {
        let n = heights.len();
        CrackState {
            heights,
            broken: vec![false; n],
            depth,
            tip: 0,
            highest_broken: None,
        }
    }

    /// Number of interface beams.
    pub fn len(&self) -> usize {
        self.heights.len()
    }

    /// Whether the interface has no beams.
    pub fn is_empty(&self) -> bool {
        self.heights.is_empty()
    }

    /// Heights of the beams by position (m).
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// Whether the beam at each position is broken.
    pub fn broken(&self) -> &[bool] {
        &self.broken
    }

    /// Position of the tip (`len()` once all are broken).
    pub fn tip(&self) -> usize {
        self.tip
    }

    /// Height of the tip (m): the depth once all are broken.
    pub fn tip_height(&self) -> f64 {
        self.height_of(self.tip)
    }

    fn height_of(&self, position: usize) -> f64 {
        self.heights.get(position).copied().unwrap_or(self.depth)
    }

    /// Position of the end of the FPZ: the highest broken beam above the tip,
    /// or the tip when the FPZ is empty.
    pub fn fpz_end(&self) -> usize {
        match self.highest_broken {
            Some(h) if h > self.tip => h,
            _ => self.tip,
        }
    }

    /// FPZ length: height of its end − tip height (m; 0 when empty).
    pub fn fpz_length(&self) -> f64 {
        self.height_of(self.fpz_end()) - self.tip_height()
    }

    /// Whether the tip lies at or above half the depth (or the bar is cut).
    pub fn tip_at_half_height(&self) -> bool {
        self.tip_height() >= 0.5 * self.depth
    }

    /// Breaks the beam at `position` and classifies the break.
    pub fn break_beam(&mut self, position: usize) -> Result<ClassifiedBreak, CrackError> {
        match self.broken.get(position) {
            None => return Err(CrackError::UnknownPosition(position)),
            Some(true) => return Err(CrackError::BrokenTwice(position)),
            Some(false) => {}
        }
        let tip_before = self.tip_height();
        let end = self.fpz_end();
        let fpz_end_before = self.height_of(end);
        let class = if position == self.tip {
            BreakClass::TipJump
        } else if position > end {
            BreakClass::Nucleation
        } else {
            BreakClass::InsideFpz
        };
        self.broken[position] = true;
        self.highest_broken = Some(self.highest_broken.map_or(position, |h| h.max(position)));
        while self.tip < self.broken.len() && self.broken[self.tip] {
            self.tip += 1;
        }
        let tip_after = self.tip_height();
        let length = match class {
            BreakClass::TipJump => tip_after - tip_before,
            BreakClass::Nucleation => self.heights[position] - fpz_end_before,
            BreakClass::InsideFpz => f64::NAN,
        };
        Ok(ClassifiedBreak {
            position,
            class,
            length,
            tip_before,
            fpz_end_before,
            tip_after,
            fpz_length_after: self.fpz_length(),
        })
    }
}

/// Replays breaks (positions in the interface order, with their steps, in time
/// order) and returns the state at the end of the first time step after whose
/// breaks the tip lies at or above half the depth, with the number of breaks
/// applied; `None` if the tip never gets there. This is the moment at which
/// `shatter bend` writes `half_height.csv` (it checks once per step, after all
/// of the step's breaks).
pub fn half_height_state(
    heights: Vec<f64>,
    depth: f64,
    breaks: &[(u64, usize)],
) -> Result<Option<(CrackState, usize)>, CrackError> {
    let mut state = CrackState::new(heights, depth);
    let mut k = 0;
    while k < breaks.len() {
        let step = breaks[k].0;
        while k < breaks.len() && breaks[k].0 == step {
            state.break_beam(breaks[k].1)?;
            k += 1;
        }
        if state.tip_at_half_height() {
            return Ok(Some((state, k)));
        }
    }
    Ok(None)
}

// ---------------------------------------------------------------- profiles (A5, A6)

/// Distances ahead of the tip of every beam above it (positions > tip), in
/// units of `l_p`, with whether it is broken (A5).
pub fn damage_ahead(state: &CrackState, l_p: f64) -> Vec<(f64, bool)> {
    let tip_height = state.tip_height();
    (state.tip() + 1..state.len())
        .map(|p| ((state.heights()[p] - tip_height) / l_p, state.broken()[p]))
        .collect()
}

/// One beam of the interface at the moment of the profiles: height (m), intact,
/// axial stress (Pa, tension positive).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressedBeam {
    /// Height above the bottom edge (m).
    pub height: f64,
    /// Whether the beam is intact.
    pub intact: bool,
    /// Axial stress E·ε (Pa, tension positive).
    pub stress: f64,
}

/// The tip (the first intact beam by height) of `beams` sorted by height and,
/// for it and every beam above it, (distance ahead of the tip in `l_p`, stress
/// carried: the beam's stress if intact, 0 if broken, intact) (A6). Empty if no
/// beam is intact.
pub fn stress_ahead(beams: &[StressedBeam], l_p: f64) -> Vec<(f64, f64, bool)> {
    let Some(tip) = beams.iter().position(|b| b.intact) else {
        return Vec::new();
    };
    let h = beams[tip].height;
    beams[tip..]
        .iter()
        .map(|b| {
            (
                (b.height - h) / l_p,
                if b.intact { b.stress } else { 0.0 },
                b.intact,
            )
        })
        .collect()
}

/// Linear bin index of a distance r ≥ 0 in bins [k w, (k+1) w).
#[inline]
pub fn linear_bin(r: f64, width: f64) -> usize {
    (r / width).floor().max(0.0) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brk(step: u64, height: f64) -> InterfaceBreak {
        InterfaceBreak {
            step,
            time: step as f64 * 0.5,
            beam: 0,
            height,
        }
    }

    #[test]
    fn bursts_join_breaks_closer_than_t_corr() {
        // gaps 3, 10, 0, 12, 9 with t_corr = 10 steps: a gap of exactly 10 splits
        let steps = [0, 3, 13, 13, 25, 34];
        assert_eq!(burst_ranges(&steps, 10.0), vec![0..2, 2..4, 4..6]);
        assert_eq!(burst_ranges(&steps, 10.5), vec![0..4, 4..6]);
        assert_eq!(
            burst_ranges(&steps, 1.0),
            vec![0..1, 1..2, 2..4, 4..5, 5..6]
        );
        assert!(burst_ranges(&[], 10.0).is_empty());
    }

    #[test]
    fn bursts_sizes_durations_spread_filter_and_waiting_times() {
        let l_p = 1.0;
        // burst A: steps 0, 2, 4 at heights 0, 1, 2: h = 2, h/Δ = 2/3, kept
        // burst B: steps 20, 21 at heights 3, 9: h = 6, h/Δ = 3 > 2, dropped
        // burst C: step 40 alone at height 4: h = 0, kept
        // burst D: steps 60, 61, 62, 63 at 5, 6, 5, 13: h = 1+1+8 = 10, h/Δ = 2.5, dropped
        // burst E: steps 80, 85 at 7, 11: h = 4, h/Δ = 2 (not > 2), kept
        let breaks = [
            brk(0, 0.0),
            brk(2, 1.0),
            brk(4, 2.0),
            brk(20, 3.0),
            brk(21, 9.0),
            brk(40, 4.0),
            brk(60, 5.0),
            brk(61, 6.0),
            brk(62, 5.0),
            brk(63, 13.0),
            brk(80, 7.0),
            brk(85, 11.0),
        ];
        let mut options = BurstOptions {
            t_corr_steps: 10.0,
            max_spread_per_break: 2.0 * l_p,
            waiting: WaitingTimes::BeforeFilter,
        };
        let b = detect_bursts(&breaks, &options);
        let sizes: Vec<usize> = b.iter().map(|b| b.size).collect();
        assert_eq!(sizes, [3, 2, 1, 4, 2]);
        let firsts: Vec<usize> = b.iter().map(|b| b.first).collect();
        assert_eq!(firsts, [0, 3, 5, 6, 10]);
        let spreads: Vec<f64> = b.iter().map(|b| b.spread).collect();
        assert_eq!(spreads, [2.0, 6.0, 0.0, 10.0, 4.0]);
        let kept: Vec<bool> = b.iter().map(|b| b.kept).collect();
        assert_eq!(kept, [true, false, true, false, true]);
        let durations: Vec<u64> = b.iter().map(|b| b.duration_steps).collect();
        assert_eq!(durations, [4, 1, 0, 3, 5]);
        assert_eq!(b[0].duration, 2.0); // times are step / 2
        // before the filter: 20−4, 40−21, 60−40, 80−63, none
        let waits: Vec<Option<u64>> = b.iter().map(|b| b.waiting_steps).collect();
        assert_eq!(waits, [Some(16), Some(19), Some(20), Some(17), None]);
        assert_eq!(b[0].waiting_time, 8.0);
        assert!(b[4].waiting_time.is_nan());
        // after the filter: A→C 40−4, C→E 80−40, dropped bursts none
        options.waiting = WaitingTimes::AfterFilter;
        let b = detect_bursts(&breaks, &options);
        let waits: Vec<Option<u64>> = b.iter().map(|b| b.waiting_steps).collect();
        assert_eq!(waits, [Some(36), None, Some(40), None, None]);
    }

    /// 10 beams at heights 0..9 (l_p = 1) in a bar of depth 10.
    fn ten() -> CrackState {
        CrackState::new((0..10).map(f64::from).collect(), 10.0)
    }

    fn apply(state: &mut CrackState, order: &[usize]) -> Vec<ClassifiedBreak> {
        order
            .iter()
            .map(|&p| state.break_beam(p).unwrap())
            .collect()
    }

    #[test]
    fn tip_fpz_jumps_and_nucleations_on_a_hand_made_sequence() {
        use BreakClass::*;
        let mut s = ten();
        assert_eq!((s.tip(), s.fpz_end(), s.fpz_length()), (0, 0, 0.0));
        // 0: tip jump 0→1 (l = 1); FPZ empty
        // 3: nucleation ahead of an empty FPZ: distance from the tip 1 → 2
        // 5: nucleation ahead of the FPZ [1, 3]: l = 5 − 3 = 2
        // 2: inside the FPZ [1, 5]
        // 1: tip jump 1 → 4 (2, 3 broken): l = 3; FPZ [4, 5], length 1
        // 4: tip jump 4 → 6 (5 broken): l = 2; FPZ empty
        // 9: nucleation from the tip 6: l = 3
        // 7: inside the FPZ [6, 9]
        // 6: tip jump 6 → 8: l = 2; FPZ [8, 9]
        // 8: tip jump 8 → the depth 10 (9 broken, the bar is cut): l = 2
        let classes = apply(&mut s, &[0, 3, 5, 2, 1, 4, 9, 7, 6, 8]);
        let expected = [
            (TipJump, 1.0, 1.0, 0.0),
            (Nucleation, 2.0, 1.0, 2.0),
            (Nucleation, 2.0, 1.0, 4.0),
            (InsideFpz, f64::NAN, 1.0, 4.0),
            (TipJump, 3.0, 4.0, 1.0),
            (TipJump, 2.0, 6.0, 0.0),
            (Nucleation, 3.0, 6.0, 3.0),
            (InsideFpz, f64::NAN, 6.0, 3.0),
            (TipJump, 2.0, 8.0, 1.0),
            (TipJump, 2.0, 10.0, 0.0),
        ];
        for (k, (c, (class, length, tip_after, fpz))) in classes.iter().zip(expected).enumerate() {
            assert_eq!(c.class, class, "break {k}");
            if length.is_nan() {
                assert!(c.length.is_nan(), "break {k}: length {}", c.length);
            } else {
                assert_eq!(c.length, length, "break {k}");
            }
            assert_eq!(c.tip_after, tip_after, "break {k}");
            assert_eq!(c.fpz_length_after, fpz, "break {k}");
        }
        // before-states: the 3rd break saw the tip at 1 and the FPZ ending at 3
        assert_eq!(
            (classes[2].tip_before, classes[2].fpz_end_before),
            (1.0, 3.0)
        );
        // an empty FPZ ends at the tip
        assert_eq!(
            (classes[1].tip_before, classes[1].fpz_end_before),
            (1.0, 1.0)
        );
        assert_eq!(s.tip(), 10);
        assert_eq!(s.break_beam(3), Err(CrackError::BrokenTwice(3)));
        assert_eq!(s.break_beam(10), Err(CrackError::UnknownPosition(10)));
    }

    #[test]
    fn jump_lengths_sum_to_the_tip_advance() {
        // whatever the order, Σ l_CTJ = final tip − first tip
        let mut s = ten();
        let c = apply(&mut s, &[4, 0, 2, 1, 3, 7]);
        let jumps: f64 = c
            .iter()
            .filter(|c| c.class == BreakClass::TipJump)
            .map(|c| c.length)
            .sum();
        assert_eq!(s.tip(), 5);
        assert_eq!(jumps, 5.0);
        // 4 nucleates; jumps 0 → 1, 1 → 3 (2 broken), 3 → 5 (4 broken)
        let last_jump = c[4];
        assert_eq!(
            (last_jump.class, last_jump.length),
            (BreakClass::TipJump, 2.0)
        );
    }

    #[test]
    fn half_height_moment_counts_the_whole_step() {
        // heights 0..9, depth 10: half height 5. Steps: 1 {0}, 2 {1, 2}, 3 {3, 4, 8}, 4 {5}
        let breaks = [(1, 0), (2, 1), (2, 2), (3, 3), (3, 4), (3, 8), (4, 5)];
        let (state, applied) = half_height_state((0..10).map(f64::from).collect(), 10.0, &breaks)
            .unwrap()
            .unwrap();
        // after step 3 the tip is at 5 = half height: all of step 3 applied, 8 included
        assert_eq!(applied, 6);
        assert_eq!(state.tip(), 5);
        assert!(state.broken()[8]);
        let ahead = damage_ahead(&state, 1.0);
        assert_eq!(
            ahead,
            vec![(1.0, false), (2.0, false), (3.0, true), (4.0, false)]
        );
        // never reaching half height
        let none = half_height_state((0..10).map(f64::from).collect(), 10.0, &breaks[..3]).unwrap();
        assert!(none.is_none());
    }

    #[test]
    fn stress_ahead_starts_at_the_tip_and_zeroes_broken_beams() {
        let b = |height: f64, intact: bool, stress: f64| StressedBeam {
            height,
            intact,
            stress,
        };
        let beams = [
            b(0.0, false, 0.0),
            b(1.0, false, 0.0),
            b(2.0, true, 9.0),
            b(3.0, false, 5.0),
            b(4.0, true, -2.0),
        ];
        let s = stress_ahead(&beams, 0.5);
        assert_eq!(
            s,
            vec![(0.0, 9.0, true), (2.0, 0.0, false), (4.0, -2.0, true)]
        );
        assert!(stress_ahead(&beams[..2], 1.0).is_empty());
        assert_eq!(linear_bin(0.0, 1.0), 0);
        assert_eq!(linear_bin(2.99, 1.0), 2);
        assert_eq!(linear_bin(3.0, 1.5), 2);
    }
}
