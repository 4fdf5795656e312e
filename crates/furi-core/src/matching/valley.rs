//! The lowest point of a template's fit over offset and tempo together, near the best
//! place of a grid.
//!
//! A template held at its boundary and slid at several tempos fits almost as well a
//! little later and a little faster: the low ground of its cost is a diagonal valley
//! across offset and tempo. Refining the tempo at the grid's best offset and then the
//! offset at that tempo stops wherever the grid's tempos happen to cross the valley,
//! so the boundary moves with where the grid falls, which is the take's own tempo: the
//! same take played slower gave another boundary. A simplex over both at once
//! (Nelder and Mead) walks along the valley to its floor.
//!
//! Written here rather than taken from an optimisation crate: it is two parameters
//! in a box with a fixed budget of evaluations, and argmin, the well-kept one,
//! brings a framework of solvers, observers and executors for what is forty lines.

/// Where the search may go: offsets (session frames) and tempos (session frames per
/// teacher frame), both inclusive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bounds {
    pub offsets: (f64, f64),
    pub tempos: (f64, f64),
}

/// The lowest cost found, where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Lowest {
    pub offset: f64,
    pub tempo: f64,
    pub cost: f64,
}

/// Evaluations at most: the grid has placed the start within a frame and a tempo
/// step of the floor.
const BUDGET: usize = 60;
/// The simplex has closed on a point when its offsets lie within this many frames
/// and its tempos within this factor of one another.
const OFFSET_TOLERANCE: f64 = 0.01;
const TEMPO_TOLERANCE: f64 = 1e-4;

/// The lowest point of `cost` (None where the fit cannot be judged: taken as no
/// better than anywhere) inside `bounds`, from `start` and its cost, with the
/// simplex's first steps `steps` (frames, and a factor of tempo).
pub(crate) fn lowest(
    cost: &dyn Fn(f64, f64) -> Option<f64>,
    start: Lowest,
    steps: (f64, f64),
    bounds: Bounds,
) -> Lowest {
    // Tempo is searched on its logarithm: a factor either way is the same step.
    let inside = |p: [f64; 2]| {
        let tempo = p[1].exp();
        (bounds.offsets.0..=bounds.offsets.1).contains(&p[0])
            && (bounds.tempos.0..=bounds.tempos.1).contains(&tempo)
    };
    let value = |p: [f64; 2]| -> f64 {
        if !inside(p) {
            return f64::INFINITY;
        }
        cost(p[0], p[1].exp())
            .filter(|c| c.is_finite())
            .unwrap_or(f64::INFINITY)
    };
    let first = [start.offset, start.tempo.ln()];
    let mut simplex = [
        (first, start.cost),
        towards(first, [steps.0, 0.0], &value),
        towards(first, [0.0, steps.1.ln()], &value),
    ];
    let mut spent = 2;
    while spent + 2 <= BUDGET && !closed(&simplex) {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let centroid = mid(simplex[0].0, simplex[1].0);
        let worst = simplex[2];
        let reflected = along(centroid, worst.0, -1.0);
        let r = value(reflected);
        spent += 1;
        if r < simplex[0].1 {
            let expanded = along(centroid, worst.0, -2.0);
            let e = value(expanded);
            spent += 1;
            simplex[2] = if e < r { (expanded, e) } else { (reflected, r) };
        } else if r < simplex[1].1 {
            simplex[2] = (reflected, r);
        } else {
            let contracted = along(centroid, worst.0, 0.5);
            let c = value(contracted);
            spent += 1;
            if c < worst.1 {
                simplex[2] = (contracted, c);
            } else {
                // Shrink towards the best.
                let best = simplex[0].0;
                for vertex in &mut simplex[1..] {
                    let p = mid(best, vertex.0);
                    *vertex = (p, value(p));
                }
                spent += 2;
            }
        }
    }
    let (p, c) = simplex
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((first, start.cost));
    if c < start.cost {
        Lowest {
            offset: p[0],
            tempo: p[1].exp(),
            cost: c,
        }
    } else {
        start
    }
}

fn towards(p: [f64; 2], step: [f64; 2], value: &dyn Fn([f64; 2]) -> f64) -> ([f64; 2], f64) {
    let q = [p[0] + step[0], p[1] + step[1]];
    (q, value(q))
}

fn mid(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0]
}

/// The point `t` of the way from `centroid` to `p` (negative: beyond the centroid,
/// away from `p`).
fn along(centroid: [f64; 2], p: [f64; 2], t: f64) -> [f64; 2] {
    [
        centroid[0] + t * (p[0] - centroid[0]),
        centroid[1] + t * (p[1] - centroid[1]),
    ]
}

fn closed(simplex: &[([f64; 2], f64); 3]) -> bool {
    let spread = |k: usize| {
        let (lo, hi) = simplex
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v.0[k]), hi.max(v.0[k]))
            });
        hi - lo
    };
    spread(0) < OFFSET_TOLERANCE && spread(1) < TEMPO_TOLERANCE
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A narrow diagonal valley, its floor lowest at offset 10.3, tempo 1.1: along it
    /// a later offset goes with a slower tempo.
    fn valley(x: f64, tempo: f64) -> Option<f64> {
        let along = (x - 10.3) + 20.0 * (tempo.ln() - 1.1f64.ln());
        let across = (x - 10.3) - 20.0 * (tempo.ln() - 1.1f64.ln());
        Some(0.01 * along * along + across * across)
    }

    fn bounds() -> Bounds {
        Bounds {
            offsets: (0.0, 20.0),
            tempos: (0.8, 1.4),
        }
    }

    #[test]
    fn walks_along_a_diagonal_valley_to_its_floor() {
        // A grid point on the valley's side, 3 frames and a tempo step away.
        let start = Lowest {
            offset: 13.0,
            tempo: 1.1 * 1.068,
            cost: valley(13.0, 1.1 * 1.068).unwrap(),
        };
        let found = lowest(&valley, start, (1.0, 1.068f64.sqrt()), bounds());
        assert!((found.offset - 10.3).abs() < 0.05, "{found:?}");
        assert!((found.tempo - 1.1).abs() < 0.005, "{found:?}");
    }

    #[test]
    fn stays_inside_its_bounds_and_never_ends_worse() {
        let start = Lowest {
            offset: 19.5,
            tempo: 1.35,
            cost: valley(19.5, 1.35).unwrap(),
        };
        let tight = Bounds {
            offsets: (18.0, 20.0),
            tempos: (1.3, 1.4),
        };
        let found = lowest(&valley, start, (1.0, 1.03), tight);
        assert!((18.0..=20.0).contains(&found.offset), "{found:?}");
        assert!((1.3..=1.4).contains(&found.tempo), "{found:?}");
        assert!(found.cost <= start.cost);
    }

    #[test]
    fn places_it_cannot_judge_are_not_taken() {
        let blind = |x: f64, tempo: f64| if x < 12.0 { None } else { valley(x, tempo) };
        let start = Lowest {
            offset: 12.5,
            tempo: 1.1,
            cost: blind(12.5, 1.1).unwrap(),
        };
        let found = lowest(&blind, start, (1.0, 1.03), bounds());
        assert!(found.offset >= 12.0, "{found:?}");
    }
}
