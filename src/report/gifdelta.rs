//! GIF frames that store only what changed since the previous frame.
//!
//! Every frame is shown over the previous one (disposal "keep"), so a frame can be cropped to
//! the box around the pixels that changed and mark the unchanged pixels inside it transparent.
//! The animation looks the same as with full frames, and there is far less to LZW-encode.

use std::borrow::Cow;

/// The GIF frame that turns `prev` into `cur` (both `w` x `h` palette indices, row-major), or
/// the whole of `cur` when there is no `prev`. Unchanged pixels inside the changed box are
/// `transparent`, an index `cur` does not use. The delay is left at 0.
pub fn frame(
    prev: Option<&[u8]>,
    cur: &[u8],
    w: u16,
    h: u16,
    transparent: u8,
) -> gif::Frame<'static> {
    let (wu, hu) = (usize::from(w), usize::from(h));
    debug_assert_eq!(cur.len(), wu * hu);
    let Some(prev) = prev else {
        return gif::Frame {
            width: w,
            height: h,
            buffer: Cow::Owned(cur.to_vec()),
            ..gif::Frame::default()
        };
    };
    let Some((x0, x1, y0, y1)) = changed_box(prev, cur, wu) else {
        // Nothing changed: one transparent pixel keeps the frame (and its delay).
        return gif::Frame {
            width: 1,
            height: 1,
            transparent: Some(transparent),
            buffer: Cow::Owned(vec![transparent]),
            ..gif::Frame::default()
        };
    };
    let mut buffer = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
    for y in y0..=y1 {
        let row = y * wu;
        let (p, c) = (&prev[row + x0..=row + x1], &cur[row + x0..=row + x1]);
        buffer.extend(
            p.iter()
                .zip(c)
                .map(|(&p, &c)| if p == c { transparent } else { c }),
        );
    }
    gif::Frame {
        left: x0 as u16,
        top: y0 as u16,
        width: (x1 - x0 + 1) as u16,
        height: (y1 - y0 + 1) as u16,
        transparent: Some(transparent),
        buffer: Cow::Owned(buffer),
        ..gif::Frame::default()
    }
}

/// The inclusive box (x0, x1, y0, y1) around the pixels where `a` and `b` differ.
fn changed_box(a: &[u8], b: &[u8], w: usize) -> Option<(usize, usize, usize, usize)> {
    let mut found: Option<(usize, usize, usize, usize)> = None;
    for (y, (ra, rb)) in a.chunks_exact(w).zip(b.chunks_exact(w)).enumerate() {
        if ra == rb {
            continue;
        }
        let first = ra.iter().zip(rb).position(|(p, c)| p != c).unwrap_or(0);
        let last = w
            - 1
            - ra.iter()
                .rev()
                .zip(rb.iter().rev())
                .position(|(p, c)| p != c)
                .unwrap_or(0);
        found = Some(match found {
            None => (first, last, y, y),
            Some((x0, x1, y0, _)) => (x0.min(first), x1.max(last), y0, y),
        });
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Draws `f` over `canvas` (w wide) as a GIF decoder does.
    fn composite(canvas: &mut [u8], w: usize, f: &gif::Frame<'_>) {
        for (i, &c) in f.buffer.iter().enumerate() {
            if Some(c) != f.transparent {
                let (x, y) = (
                    usize::from(f.left) + i % usize::from(f.width),
                    usize::from(f.top) + i / usize::from(f.width),
                );
                canvas[y * w + x] = c;
            }
        }
    }

    #[test]
    fn frames_composite_to_the_originals() {
        let (w, h) = (13u16, 7u16);
        let n = usize::from(w) * usize::from(h);
        let mut frames = vec![(0..n).map(|i| (i % 5) as u8).collect::<Vec<u8>>()];
        let mut next = frames[0].clone();
        next[3 * 13 + 4] = 9;
        next[5 * 13 + 11] = 8;
        frames.push(next.clone());
        frames.push(next.clone());
        next[0] = 7;
        next[n - 1] = 7;
        frames.push(next);
        let mut canvas = vec![255u8; n];
        for (i, cur) in frames.iter().enumerate() {
            let prev = i.checked_sub(1).map(|p| frames[p].as_slice());
            let f = frame(prev, cur, w, h, 200);
            composite(&mut canvas, usize::from(w), &f);
            assert_eq!(&canvas, cur, "frame {i}");
        }
        let f = frame(Some(&frames[0]), &frames[1], w, h, 200);
        assert_eq!((f.left, f.top, f.width, f.height), (4, 3, 8, 3));
        let f = frame(Some(&frames[1]), &frames[2], w, h, 200);
        assert_eq!((f.width, f.height), (1, 1));
    }
}
