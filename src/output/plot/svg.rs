//! Small pieces for writing SVG by hand: numbers, escaped text, axis ticks, and a placer that
//! keeps labels from overlapping.

/// A number for an attribute: at most `digits` decimals, no trailing zeros, never `NaN`.
pub fn num(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// Text for SVG content or an attribute.
pub fn esc(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Round tick values within `lo..=hi`, at a step of 1, 2 or 5 times a power of ten, about
/// `want` of them.
pub fn ticks(lo: f64, hi: f64, want: usize) -> Vec<f64> {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return vec![];
    }
    let raw = span / want.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).take(1000).map(|k| k as f64 * step).collect()
}

/// The width in pixels of a label in the plots' sans-serif font at `size` px (an estimate that
/// errs on the wide side, so that labels judged apart are apart).
pub fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * size * 0.62
}

/// Labels placed so that none overlaps another: each is a box in pixels, kept only if it meets
/// no box placed before.
#[derive(Default)]
pub struct Placer {
    boxes: Vec<[f64; 4]>,
}

impl Placer {
    /// Takes the box `[x0, y0, x1, y1]` if it is free (with a gap of `pad`), and says so.
    pub fn take(&mut self, b: [f64; 4], pad: f64) -> bool {
        let hits = |o: &[f64; 4]| b[0] < o[2] + pad && o[0] < b[2] + pad && b[1] < o[3] + pad && o[1] < b[3] + pad;
        if self.boxes.iter().any(hits) {
            return false;
        }
        self.boxes.push(b);
        true
    }
}

/// How far `r` lies from the segment from `p` to `q`: a point on the line beyond either end (a
/// path that turns back along itself) is as far as it is from that end.
fn off_line(p: (f64, f64), q: (f64, f64), r: (f64, f64)) -> f64 {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let len2 = dx * dx + dy * dy;
    let u = if len2 > 1e-24 { (((r.0 - p.0) * dx + (r.1 - p.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (r.0 - p.0 - u * dx).hypot(r.1 - p.1 - u * dy)
}

/// Points in the view's mm, thinned to what `tol` mm can show: Ramer–Douglas–Peucker on
/// chunks, so that the work stays linear in the number of points.
pub fn simplify(pts: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    const CHUNK: usize = 512;
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut start = 0;
    while start + 1 < pts.len() {
        let end = (start + CHUNK).min(pts.len() - 1);
        let mut keep = vec![false; end - start + 1];
        keep[0] = true;
        keep[end - start] = true;
        let mut stack = vec![(start, end)];
        while let Some((a, b)) = stack.pop() {
            let mut worst = (0.0, a);
            for (i, r) in pts.iter().enumerate().take(b).skip(a + 1) {
                let d = off_line(pts[a], pts[b], *r);
                if d > worst.0 {
                    worst = (d, i);
                }
            }
            if worst.0 > tol {
                keep[worst.1 - start] = true;
                stack.push((a, worst.1));
                stack.push((worst.1, b));
            }
        }
        // The chunk's first point is the last one's end: it stays only if it is a corner.
        if let [.., a, b] = out[..] {
            let next = keep.iter().enumerate().skip(1).find(|(_, k)| **k).map(|(i, _)| pts[start + i]);
            if next.is_some_and(|c| off_line(a, c, b) <= tol) {
                out.pop();
            }
        }
        let first = if out.is_empty() { 0 } else { 1 };
        out.extend(keep.iter().enumerate().skip(first).filter(|(_, k)| **k).map(|(i, _)| pts[start + i]));
        start = end;
    }
    if out.is_empty() {
        out.extend(pts.first());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(ticks(0.0, 10.0, 5), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        let t = ticks(-37.0, 412.0, 6);
        assert!(t.iter().all(|v| (-37.0..=412.0).contains(v)) && t.len() >= 4 && t.len() <= 12, "{t:?}");
        assert!(ticks(1.0, 1.0, 5).is_empty() && ticks(0.0, f64::NAN, 5).is_empty());
    }

    #[test]
    fn a_label_that_overlaps_one_placed_is_refused() {
        let mut p = Placer::default();
        assert!(p.take([0.0, 0.0, 10.0, 10.0], 0.0));
        assert!(!p.take([5.0, 5.0, 15.0, 15.0], 0.0));
        assert!(p.take([11.0, 0.0, 20.0, 10.0], 0.0));
        assert!(!p.take([21.0, 0.0, 30.0, 10.0], 2.0));
        assert_eq!(num(1.500, 2), "1.5");
        assert_eq!(num(-0.001, 2), "0");
        assert_eq!(esc("a<b&\"c\""), "a&lt;b&amp;&quot;c&quot;");
    }
}
