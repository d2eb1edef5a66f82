//! The server bench's memory over its window: RSS sampled every 0.5 s, the means of the
//! window's first and last quarters, and the trend over its last 30 s (the issue's "growth
//! over the last 30 s"), a least-squares line since RSS steps up and down within each
//! second.

use std::time::{Duration, Instant};

use super::measure::rss_mb;

/// Mean RSS over the first and last quarters of a window, and its trend over the last 30 s.
pub(super) struct RssQuarters {
    pub first_quarter: f64,
    pub last_quarter: f64,
    /// The fitted RSS (30 s before the end, at the end), when the window is that long.
    pub last_30s: Option<(f64, f64)>,
}

/// The least-squares line through the samples of the last 30 s, `samples` being (seconds
/// into the window, MiB) in time order: its values 30 s before the last sample and at it.
/// `None` when the samples span less than 30 s.
fn last_30s(samples: &[(f64, f64)]) -> Option<(f64, f64)> {
    let (first_s, _) = *samples.first()?;
    let (end_s, _) = *samples.last()?;
    let from = end_s - 30.0;
    if first_s > from + 1e-9 {
        return None;
    }
    let last: Vec<(f64, f64)> = samples
        .iter()
        .copied()
        .filter(|s| s.0 >= from - 1e-9)
        .collect();
    let n = last.len() as f64;
    let mean_t = last.iter().map(|s| s.0).sum::<f64>() / n;
    let mean_r = last.iter().map(|s| s.1).sum::<f64>() / n;
    let sxx: f64 = last.iter().map(|s| (s.0 - mean_t).powi(2)).sum();
    let sxy: f64 = last.iter().map(|s| (s.0 - mean_t) * (s.1 - mean_r)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let at = |t: f64| mean_r + slope * (t - mean_t);
    Some((at(from), at(end_s)))
}

/// Waits out the window that started at `start`, sampling this process's RSS (and calling
/// `also`) every 0.5 s.
pub(super) async fn rss_over(
    start: Instant,
    seconds: f64,
    mut also: impl FnMut() -> anyhow::Result<()>,
) -> anyhow::Result<RssQuarters> {
    const EVERY: Duration = Duration::from_millis(500);
    let window = Duration::from_secs_f64(seconds);
    // (seconds into the window, MiB).
    let mut samples = vec![(0.0, rss_mb()?)];
    loop {
        let left = window.saturating_sub(start.elapsed());
        if left.is_zero() {
            break;
        }
        tokio::time::sleep(left.min(EVERY)).await;
        samples.push((start.elapsed().as_secs_f64(), rss_mb()?));
        also()?;
    }
    let mean = |keep: &dyn Fn(f64) -> bool| {
        let v: Vec<f64> = samples.iter().filter(|s| keep(s.0)).map(|s| s.1).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    Ok(RssQuarters {
        first_quarter: mean(&|at| at <= 0.25 * seconds),
        last_quarter: mean(&|at| at >= 0.75 * seconds),
        last_30s: last_30s(&samples),
    })
}

#[cfg(test)]
mod tests {
    use super::last_30s;

    fn close(a: Option<(f64, f64)>, b: (f64, f64)) -> bool {
        a.is_some_and(|a| (a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9)
    }

    #[test]
    fn the_last_30_s_are_the_line_through_their_samples() {
        // Every 0.5 s over 60 s: 500 MiB rising 1 MiB a second until 30 s, then flat.
        let samples: Vec<(f64, f64)> = (0..=120)
            .map(|k| {
                let t = k as f64 * 0.5;
                (t, 500.0 + t.min(30.0))
            })
            .collect();
        assert!(
            close(last_30s(&samples), (530.0, 530.0)),
            "flat: {:?}",
            last_30s(&samples)
        );
        // Rising 1 MiB a second throughout: 30 MiB over the last 30 s.
        let rising: Vec<(f64, f64)> = samples.iter().map(|s| (s.0, 500.0 + s.0)).collect();
        assert!(
            close(last_30s(&rising), (530.0, 560.0)),
            "{:?}",
            last_30s(&rising)
        );
        // A step up and down within a second, around a flat line, moves the line little.
        let mut steps = samples.clone();
        steps[100].1 += 10.0;
        let (a, b) = last_30s(&steps).unwrap();
        assert!((b - a).abs() < 0.5, "{a} -> {b}");
        // Shorter than 30 s: nothing to say.
        assert_eq!(last_30s(&samples[..59]), None);
        assert_eq!(last_30s(&[]), None);
    }
}
