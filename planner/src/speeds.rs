//! The speeds where the pieces of a chain join: as high as both pieces' limits and the distances
//! before and after allow — a backward pass (each piece can slow to what follows), then a forward
//! pass (each can speed up from what precedes), as a CNC look-ahead does. Linear in the pieces.

use crate::profile::{self, Limits, Profile};

/// A piece as the speed passes see it: its length, its limits, and the speed along the next
/// piece per unit of speed along this one where they join.
pub(crate) type Item = (f64, Limits, f64);

/// Entry and exit speed of each piece of a chain that starts at most at `v_start` and ends at
/// most at `v_end`.
pub(crate) fn junction_speeds(items: &[Item], v_start: f64, v_end: f64) -> Vec<(f64, f64)> {
    let n = items.len();
    let mut v = vec![(0.0, 0.0); n];
    let mut next_in = 0.0;
    for i in (0..n).rev() {
        let (len, lim, rho) = items[i];
        let out = if i + 1 == n { v_end.min(lim.v) } else { lim.v.min(next_in / rho) };
        v[i] = (profile::reachable(out, len, lim.v, lim), out);
        next_in = v[i].0;
    }
    let mut prev_out = 0.0;
    for i in 0..n {
        let (len, lim, _) = items[i];
        let inn = if i == 0 { v[0].0.min(v_start) } else { v[i].0.min(prev_out * items[i - 1].2) };
        let out = v[i].1.min(profile::reachable(inn, len, lim.v, lim));
        v[i] = (inn, out);
        prev_out = out;
    }
    v
}

/// The time a chain takes: the sum of its pieces' profiles between their junction speeds.
pub(crate) fn chain_time(items: &[Item], v_start: f64, v_end: f64) -> f64 {
    items
        .iter()
        .zip(junction_speeds(items, v_start, v_end))
        .map(|(&(len, lim, _), (a, b))| Profile::new(len, a, b, lim).duration)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const LIM: Limits = Limits { v: 150.0, a: 600.0, j: 6000.0 };

    fn item() -> impl Strategy<Value = Item> {
        (0.0f64..200.0, 1.0f64..300.0, 10.0f64..2000.0, 100.0f64..20000.0, 0.3f64..3.0)
            .prop_map(|(len, v, a, j, rho)| (len, Limits { v, a, j }, rho))
    }

    /// Slack for the bisections inside `reachable` (60 halvings of a speed under 300).
    fn close(a: f64, b: f64) -> bool {
        a <= b + 1e-9 * (1.0 + b.abs())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        #[test]
        fn junction_speeds_keep_both_sides_limits_and_join_continuously(
            items in prop::collection::vec(item(), 1..12),
            v_start in 0.0f64..300.0,
            v_end in 0.0f64..300.0,
        ) {
            let v = junction_speeds(&items, v_start, v_end);
            prop_assert_eq!(v.len(), items.len());
            prop_assert!(close(v[0].0, v_start), "enters at {} over {}", v[0].0, v_start);
            prop_assert!(close(v[v.len() - 1].1, v_end), "leaves at {} over {}", v[v.len() - 1].1, v_end);
            for (i, (&(len, lim, rho), &(inn, out))) in items.iter().zip(&v).enumerate() {
                prop_assert!(inn >= 0.0 && out >= 0.0);
                prop_assert!(close(inn, lim.v) && close(out, lim.v), "piece {i}: {inn}, {out} over {}", lim.v);
                // The change of speed along the piece fits in its length, either way.
                prop_assert!(close(out, profile::reachable(inn, len, lim.v, lim)), "piece {i} cannot reach {out}");
                prop_assert!(close(inn, profile::reachable(out, len, lim.v, lim)), "piece {i} cannot slow to {out}");
                if let Some(&(next_in, _)) = v.get(i + 1) {
                    // The same motion seen from either side of the junction: within each side's limit.
                    prop_assert!((next_in - out * rho).abs() <= 1e-9 * (1.0 + next_in), "junction {i}: {out}·{rho} vs {next_in}");
                    prop_assert!(close(next_in, items[i + 1].1.v));
                }
            }
        }

        #[test]
        fn a_chains_time_is_the_sum_of_its_profiles(
            items in prop::collection::vec(item(), 1..12),
            v_start in 0.0f64..300.0,
            v_end in 0.0f64..300.0,
        ) {
            let v = junction_speeds(&items, v_start, v_end);
            let mut sum = 0.0;
            for (&(len, lim, _), &(inn, out)) in items.iter().zip(&v) {
                let p = Profile::new(len, inn, out, lim);
                // Each profile runs between the speeds the passes chose.
                prop_assert!((p.v_in - inn).abs() < 1e-12 && (p.v_out - out).abs() < 1e-12);
                prop_assert!(p.duration >= 0.0 && p.duration.is_finite());
                sum += p.duration;
            }
            prop_assert_eq!(chain_time(&items, v_start, v_end), sum);
        }
    }

    #[test]
    fn one_piece_from_rest_to_rest_is_its_own_s_curve() {
        let t = chain_time(&[(100.0, LIM, 1.0)], 0.0, 0.0);
        assert_eq!(t, Profile::new(100.0, 0.0, 0.0, LIM).duration);
        assert_eq!(junction_speeds(&[(100.0, LIM, 1.0)], 0.0, 0.0), vec![(0.0, 0.0)]);
    }

    #[test]
    fn two_long_pieces_join_at_full_speed_and_beat_a_stop() {
        let chain = [(200.0, LIM, 1.0), (200.0, LIM, 1.0)];
        let v = junction_speeds(&chain, 0.0, 0.0);
        assert_eq!(v[0].1, LIM.v);
        assert_eq!(v[1].0, LIM.v);
        let stop = 2.0 * Profile::new(200.0, 0.0, 0.0, LIM).duration;
        assert!(chain_time(&chain, 0.0, 0.0) < stop);
        // Joined at full speed, the chain is one S-curve over the whole length.
        let whole = Profile::new(400.0, 0.0, 0.0, LIM).duration;
        assert!((chain_time(&chain, 0.0, 0.0) - whole).abs() < 1e-9);
    }

    #[test]
    fn a_slow_piece_between_fast_ones_sets_the_speed_either_side_of_it() {
        let slow = Limits { v: 20.0, ..LIM };
        let v = junction_speeds(&[(200.0, LIM, 1.0), (1.0, slow, 1.0), (200.0, LIM, 1.0)], 0.0, 0.0);
        assert_eq!(v[0].1, 20.0);
        assert_eq!(v[1], (20.0, 20.0));
        assert_eq!(v[2].0, 20.0);
    }

    #[test]
    fn the_junction_factor_converts_speeds_between_parameters() {
        // Speed along the next piece is twice the speed along this one where they join.
        let v = junction_speeds(&[(200.0, LIM, 2.0), (200.0, LIM, 1.0)], 0.0, 0.0);
        assert_eq!(v[0].1, LIM.v / 2.0, "the next piece's limit, seen from this one");
        assert_eq!(v[1].0, LIM.v);
    }
}
