//! Chains: runs of pieces joined by corner paths, each crossed on one look-ahead of speeds
//! ([`crate::speeds`]), and every segment placed in plan time.
//!
//! A chain begins at a move's start and runs through every corner until a move ends at rest
//! (FINE, or a zone not flown), or a WAIT or MAGNET stops the arm; a PRINT does not. Within a
//! chain, runs of similar pieces share one profile, so the speed changes smoothly across a
//! drawing's many short pieces. A chain that still takes longer than stopping at every target
//! (the corners were judged one by one) is played with a stop at every target instead.

use crate::moves::Body;
use crate::plan::{Piece, Segment};
use crate::profile::{Limits, Profile};
use crate::speeds::{junction_speeds, Item};
use armc_lang::span::Span;

/// Pieces in a row whose limits differ by less than this ratio share one profile.
const SIMILAR: f64 = 0.8;

/// Puts each move's body after its corner (`bodies`, by segment), runs one speed profile along
/// each chain of pieces joined by corners, and places every segment in time. `originals`: each
/// move's whole body, to stop at every target instead where that is faster. Returns the moves
/// whose zone was given up for that, in order.
pub(crate) fn time(segments: &mut [Segment], bodies: Vec<Option<Body>>, originals: &[Option<Body>]) -> Vec<Span> {
    for (seg, body) in segments.iter_mut().zip(bodies) {
        if let Some(b) = body {
            seg.pieces.push(Piece::new(b.curve, b.len, b.lim, false, 1.0));
        }
    }
    let mut stopped = Vec::new();
    // Chains: runs of pieces where each one after the first is a corner or follows one.
    let mut chain: Vec<(usize, usize)> = Vec::new();
    for i in 0..segments.len() {
        for k in 0..segments[i].pieces.len() {
            let joins = segments[i].pieces[k].corner || (k > 0 && segments[i].pieces[k - 1].corner);
            if !joins && !chain.is_empty() {
                profile_chain(segments, &chain, originals, &mut stopped);
                chain.clear();
            }
            chain.push((i, k));
        }
        if segments[i].kind.rests() && !chain.is_empty() {
            profile_chain(segments, &chain, originals, &mut stopped);
            chain.clear();
        }
    }
    if !chain.is_empty() {
        profile_chain(segments, &chain, originals, &mut stopped);
    }
    place(segments);
    stopped
}

/// Until now each piece's times are relative to its profile's start, and a segment at rest
/// holds its duration in `t_end`: one after the other from 0, in plan time.
fn place(segments: &mut [Segment]) {
    let mut t = 0.0;
    let mut profile_t0 = 0.0;
    for seg in segments {
        seg.t_start = t;
        if seg.pieces.is_empty() {
            t += seg.t_end;
        }
        for p in &mut seg.pieces {
            if p.s0 == 0.0 {
                profile_t0 = t;
            }
            p.profile_t0 = profile_t0;
            p.t0 += profile_t0;
            p.t1 += profile_t0;
            t = p.t1;
        }
        seg.t_end = t;
    }
}

/// Speeds where the chain's pieces join, then each piece's profile. Should the chain still
/// take longer than its moves with a stop at every target, it stops at every target instead,
/// and the moves whose zone that gives up go to `stopped`.
fn profile_chain(
    segments: &mut [Segment],
    chain: &[(usize, usize)],
    originals: &[Option<Body>],
    stopped: &mut Vec<Span>,
) {
    profile_pieces(segments, chain);
    let corners = chain.iter().filter(|&&(i, k)| segments[i].pieces[k].corner).count();
    if corners == 0 {
        return;
    }
    let time: f64 = chain.iter().map(|&(i, k)| &segments[i].pieces[k]).map(|p| p.t1 - p.t0).sum();
    let mut moves: Vec<usize> = chain.iter().map(|&(i, _)| i).collect();
    moves.dedup();
    let stopping: f64 = moves
        .iter()
        .filter_map(|&i| originals[i].as_ref())
        .map(|b| Profile::new(b.len, 0.0, 0.0, b.lim).duration)
        .sum();
    if time <= stopping {
        return;
    }
    for &i in &moves {
        let Some(Body { curve, len, lim, .. }) = originals[i].clone() else { continue };
        segments[i].pieces = vec![Piece::new(curve, len, lim, false, 1.0)];
        if segments[i].zone_mm.take().is_some() {
            stopped.push(segments[i].span);
        }
    }
    // The move before the chain's first corner flew by too.
    if let Some(&first) = moves.first() {
        if segments[first].zone_mm.take().is_some() {
            stopped.push(segments[first].span);
        }
    }
}

/// Runs of similar pieces (joined with no change of parameter, limits within [`SIMILAR`] of
/// each other: a drawing's corners) share one profile, so speed changes smoothly across
/// them instead of the acceleration returning to zero at every short piece; then the speeds
/// where runs join, and each run's profile.
fn profile_pieces(segments: &mut [Segment], chain: &[(usize, usize)]) {
    let mut runs: Vec<(Vec<(usize, usize)>, Item)> = Vec::new();
    for &(i, k) in chain {
        let p = &segments[i].pieces[k];
        let similar = |a: f64, b: f64| a.min(b) >= SIMILAR * a.max(b);
        // A piece of no length (a stub both corners met in its middle) joins any run as it is.
        let empty = p.len < 1e-9;
        match runs.last_mut() {
            Some((members, (len, lim, rho)))
                if (*rho - 1.0).abs() < 1e-12
                    && (empty || (similar(lim.v, p.lim.v) && similar(lim.a, p.lim.a) && similar(lim.j, p.lim.j))) =>
            {
                members.push((i, k));
                *len += p.len;
                if !empty {
                    *lim = Limits { v: lim.v.min(p.lim.v), a: lim.a.min(p.lim.a), j: lim.j.min(p.lim.j) };
                }
                *rho = p.rho;
            }
            Some(_) | None => runs.push((vec![(i, k)], (p.len, p.lim, p.rho))),
        }
    }
    let items: Vec<Item> = runs.iter().map(|r| r.1).collect();
    for ((members, (len, lim, _)), (v_in, v_out)) in runs.iter().zip(junction_speeds(&items, 0.0, 0.0)) {
        let profile = Profile::new(*len, v_in, v_out, *lim);
        let mut s0 = 0.0;
        for &(i, k) in members {
            let p = &mut segments[i].pieces[k];
            p.profile = profile;
            p.lim = *lim;
            p.s0 = s0;
            p.t0 = profile.time_at(s0);
            s0 += p.len;
            p.t1 = if s0 >= *len { profile.duration } else { profile.time_at(s0) };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bounds::Caps;
    use crate::curve::Curve;
    use crate::plan::SegmentKind;
    use armc_robot::Joints;

    const LIM: Limits = Limits { v: 100.0, a: 1000.0, j: 10000.0 };

    fn line(len: f64, lim: Limits, corner: bool) -> Piece {
        let curve = Curve::Line { p0: [200.0, 0.0, 100.0], dir: [1.0, 0.0, 0.0], s0: 0.0 };
        Piece::new(curve, len, lim, corner, 1.0)
    }

    fn body(len: f64, lim: Limits) -> Body {
        let p = line(len, lim, false);
        Body { curve: p.curve, len, lim, caps: Caps { joint: [lim; 3], tcp: Some(lim) } }
    }

    fn segment(kind: SegmentKind, n: usize, t_end: f64) -> Segment {
        Segment {
            kind,
            span: Span::new(10 * n, 10 * n + 5),
            line: n + 1,
            t_start: 0.0,
            t_end,
            pieces: Vec::new(),
            q_start: Joints::default(),
            q_end: Joints::default(),
            v_mm_s: None,
            zone_mm: None,
            magnet: false,
            print: None,
        }
    }

    /// Three moves flying by two corners (each corner first in the next move), then a WAIT of
    /// 1 s, a PRINT and a last move; `corner` the corners' limits.
    fn program(corner: Limits) -> (Vec<Segment>, Vec<Option<Body>>, Vec<Option<Body>>) {
        let kinds = [SegmentKind::Movl, SegmentKind::Movl, SegmentKind::Movl, SegmentKind::Wait, SegmentKind::Print];
        let mut segments: Vec<Segment> =
            kinds.iter().enumerate().map(|(n, &k)| segment(k, n, if n == 3 { 1.0 } else { 0.0 })).collect();
        segments.push(segment(SegmentKind::Movl, 5, 0.0));
        for i in [1, 2] {
            segments[i].pieces.push(line(8.0, corner, true));
        }
        for i in [0, 1] {
            segments[i].zone_mm = Some(5.0);
        }
        let originals: Vec<Option<Body>> =
            (0..6).map(|n| segments[n].kind.is_move().then(|| body(100.0, LIM))).collect();
        // What the corners left of the moves: 95, 90 and 95 mm.
        let mut bodies = originals.clone();
        for (i, len) in [(0, 95.0), (1, 90.0), (2, 95.0)] {
            if let Some(b) = bodies[i].as_mut() {
                b.len = len;
            }
        }
        (segments, bodies, originals)
    }

    fn pieces(segments: &[Segment]) -> Vec<&Piece> {
        segments.iter().flat_map(|s| &s.pieces).collect()
    }

    #[test]
    fn segments_and_pieces_follow_each_other_in_time() {
        let (mut segments, bodies, originals) = program(LIM);
        let stopped = time(&mut segments, bodies, &originals);
        assert!(stopped.is_empty());
        assert_eq!(segments[0].t_start, 0.0);
        for w in segments.windows(2) {
            assert_eq!(w[0].t_end, w[1].t_start, "{:?} then {:?}", w[0].kind, w[1].kind);
        }
        for s in &segments {
            let mut t = s.t_start;
            for p in &s.pieces {
                assert_eq!(p.t0, t);
                assert!(p.t1 >= p.t0);
                t = p.t1;
            }
            if !s.pieces.is_empty() {
                assert_eq!(t, s.t_end);
            }
        }
        // The WAIT lasts its second; the PRINT takes no time.
        assert!((segments[3].t_end - segments[3].t_start - 1.0).abs() < 1e-12);
        assert_eq!(segments[4].t_start, segments[4].t_end);
    }

    #[test]
    fn a_chains_time_is_the_sum_of_its_profiles() {
        let (mut segments, bodies, originals) = program(LIM);
        time(&mut segments, bodies, &originals);
        // The chain: the three moves with their corners (before the WAIT).
        let chain: Vec<&Piece> = pieces(&segments[..3]);
        assert_eq!(chain.len(), 5);
        let mut profiles: Vec<Profile> = Vec::new();
        for p in &chain {
            if p.s0 == 0.0 {
                profiles.push(p.profile);
            }
            assert_eq!(p.profile, profiles[profiles.len() - 1], "a piece runs on its run's profile");
        }
        // Pieces of equal limits joined at speed: one run, one profile, over the whole chain.
        assert_eq!(profiles.len(), 1);
        let sum: f64 = profiles.iter().map(|p| p.duration).sum();
        let t = segments[2].t_end - segments[0].t_start;
        assert!((t - sum).abs() < 1e-9, "{t} vs {sum}");
        let len: f64 = chain.iter().map(|p| p.len).sum();
        assert!((profiles[0].distance - len).abs() < 1e-9);
        // Faster than stopping at every target.
        let stop = 3.0 * Profile::new(100.0, 0.0, 0.0, LIM).duration;
        assert!(t < stop);
    }

    #[test]
    fn dissimilar_pieces_get_profiles_of_their_own_joined_at_a_common_speed() {
        // Corners slower than the lines by more than SIMILAR allows, not so slow as to lose time.
        let slow = Limits { v: 60.0, ..LIM };
        let (mut segments, bodies, originals) = program(slow);
        time(&mut segments, bodies, &originals);
        let chain = pieces(&segments[..3]);
        for w in chain.windows(2) {
            assert_ne!(w[0].profile, w[1].profile);
            assert!((w[0].profile.v_out - w[1].profile.v_in).abs() < 1e-9, "speed continuous at the junction");
            assert_eq!(w[0].t1, w[1].t0);
        }
        // The corners are crossed within their own limit.
        assert!(chain[1].profile.peak <= 60.0 + 1e-9);
        assert!(chain.iter().all(|p| p.len < 100.0), "still flown by: no move's whole body");
        let sum: f64 = chain.iter().map(|p| p.profile.duration).sum();
        assert!((segments[2].t_end - sum).abs() < 1e-9);
    }

    #[test]
    fn a_chain_slower_than_stopping_stops_at_every_target() {
        let crawl = Limits { v: 0.5, a: 5.0, j: 50.0 };
        let (mut segments, bodies, originals) = program(crawl);
        let stopped = time(&mut segments, bodies, &originals);
        assert_eq!(stopped, vec![segments[0].span, segments[1].span]);
        for s in &segments[..3] {
            assert_eq!(s.zone_mm, None);
            assert_eq!(s.pieces.len(), 1, "the move's whole body, no corner");
            assert_eq!(s.pieces[0].len, 100.0);
            assert!(!s.pieces[0].corner);
        }
        let stop = Profile::new(100.0, 0.0, 0.0, LIM).duration;
        assert!((segments[2].t_end - 3.0 * stop).abs() < 1e-9);
    }

    #[test]
    fn a_wait_or_a_magnet_ends_a_chain_and_a_print_does_not() {
        assert!(SegmentKind::Wait.rests() && SegmentKind::Magnet.rests());
        assert!(!SegmentKind::Print.rests() && !SegmentKind::Movj.rests());
    }
}
