//! Several teacher takes of one furi: `NN_<furi>.csv` is the first, and
//! `NN_<furi>.take2.csv`, `NN_<furi>.take3.csv`, ... more takes of the same furi
//! (any marker-file extension; their spans from story.toml under the file's stem,
//! `[furi."NN_<furi>.take2"]`, or the motion rule), and any files story.toml lists
//! under `[furi.NN_<furi>] takes = [...]`. The takes are aligned onto one of
//! them, the reference matched, and make its [`Band`].

use super::Reference;
use crate::body::features::{self, FeatureSet};
use crate::compare::band::{AlignedTake, Band};
use crate::error::Error;
use crate::matching::align;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Which take is the reference matched and the band's time axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TakeChoice {
    /// `NN_<furi>.csv`, the file without a take number.
    First,
    /// The take closest to the others (least summed alignment cost): the medoid.
    Medoid,
    /// The first take for the band and the comparison, the takes' DTW barycenter
    /// ([`crate::matching::barycenter`]) for finding the furi.
    Barycenter,
}

/// A take much shorter or longer than the first than this factor is another
/// movement, not the same furi danced again: left out of the band, with a warning.
const TAKE_DURATION_RATIO_MAX: f64 = 2.0;

/// The take number of the first take listed in story.toml.
const LISTED_TAKES_AFTER: u32 = 1 << 20;

/// The furi name and take number of a file stem: `01_nami.take2` is take 2 of
/// `01_nami`; a stem without `.takeN` (N >= 2) is a first take.
pub fn take_of(stem: &str) -> (&str, u32) {
    match stem.rsplit_once(".take") {
        Some((base, n)) if !base.is_empty() => match n.parse::<u32>() {
            Ok(k) if k >= 2 && n.chars().all(|c| c.is_ascii_digit()) => (base, k),
            _ => (stem, 1),
        },
        _ => (stem, 1),
    }
}

/// Groups a story's references into one per furi, each with its other takes and
/// their band; the warnings name the files. A take without its first take is an error.
pub fn group(
    references: Vec<Reference>,
    choice: TakeChoice,
) -> Result<(Vec<Reference>, Vec<String>), Error> {
    group_listed(references, choice, &BTreeMap::new())
}

/// [`group`] with the takes story.toml lists: file stem -> (its furi, its place in
/// the list).
pub(crate) fn group_listed(
    references: Vec<Reference>,
    choice: TakeChoice,
    listed: &BTreeMap<String, (String, u32)>,
) -> Result<(Vec<Reference>, Vec<String>), Error> {
    let mut firsts: Vec<Reference> = Vec::new();
    let mut extra: Vec<(String, u32, Reference)> = Vec::new();
    for r in references {
        // story.toml's lists come after the takes numbered by name.
        let (base, take) = match listed.get(&r.name) {
            Some((furi, k)) => (furi.clone(), LISTED_TAKES_AFTER + k),
            None => {
                let (base, take) = take_of(&r.name);
                (base.to_string(), take)
            }
        };
        if take == 1 {
            firsts.push(r);
        } else {
            extra.push((base, take, r));
        }
    }
    extra.sort_by_key(|(_, take, _)| *take);
    for (base, _, r) in &extra {
        if !firsts.iter().any(|f| f.name == *base) {
            return Err(Error::config(
                &r.file,
                format!(
                    "a take of furi '{base}' without its first take (a file named {base} with a marker-file extension)"
                ),
            ));
        }
    }
    let mut warnings = Vec::new();
    let mut out = Vec::with_capacity(firsts.len());
    for first in firsts {
        let name = first.name.clone();
        let mut takes = vec![first];
        for (base, _, r) in extra.iter().filter(|(b, _, _)| *b == name) {
            match usable(&takes[0], r) {
                Ok(note) => {
                    warnings.extend(note);
                    let mut take = r.clone();
                    take.name = base.clone();
                    takes.push(take);
                }
                Err(why) => warnings.push(why),
            }
        }
        out.push(with_band(takes, choice));
    }
    Ok((out, warnings))
}

/// Whether a take can join the first's band: Err (a warning naming the file) when it
/// cannot, Ok with a warning when it can with a caveat.
fn usable(first: &Reference, take: &Reference) -> Result<Option<String>, String> {
    let ratio = take.duration().0 / first.duration().0;
    if !(ratio.is_finite()
        && (1.0 / TAKE_DURATION_RATIO_MAX..=TAKE_DURATION_RATIO_MAX).contains(&ratio))
    {
        return Err(format!(
            "teacher file {}: its furi lasts {:.2} s, the first take {} {:.2} s: not the same furi, left out of the teacher's band",
            take.file.display(),
            take.duration().0,
            first.file.display(),
            first.duration().0
        ));
    }
    let (a, b) = (&first.prepared.marker_set, &take.prepared.marker_set);
    Ok((a != b).then(|| {
        format!(
            "teacher file {}: marker set {b}, the first take {a}: the band uses the angles both measure",
            take.file.display()
        )
    }))
}

/// One take aligned onto another by their common features at the full rate of the
/// one aligned onto; the path in both files' frames, and the alignment's cost.
pub fn aligned_onto(onto: &Reference, take: &Reference) -> Option<(Vec<(usize, usize)>, f32)> {
    let set = FeatureSet::common(&onto.prepared.body, &take.prepared.body);
    let a = features::compute_range(&onto.prepared.body, &set, onto.span.range());
    let b = features::compute_range(&take.prepared.body, &set, take.span.range())
        .resampled(onto.rate());
    let alignment = align::align(b.series(), a.series())?;
    let to_take = take.rate().0 / onto.rate().0;
    let last = take.span.end.0.saturating_sub(1);
    let path = alignment
        .path
        .iter()
        .map(|&(i, j)| {
            let t = take.span.start.0 + (i as f64 * to_take).round() as usize;
            (onto.span.start.0 + j, t.min(last))
        })
        .collect();
    Some((path, alignment.cost))
}

/// The index of the take with the least summed alignment cost to the others.
fn medoid(takes: &[Reference]) -> usize {
    let n = takes.len();
    let mut cost = vec![0.0f64; n];
    for i in 0..n {
        for j in i + 1..n {
            let c = aligned_onto(&takes[i], &takes[j]).map_or(f64::INFINITY, |(_, c)| f64::from(c));
            cost[i] += c;
            cost[j] += c;
        }
    }
    (0..n)
        .min_by(|&a, &b| cost[a].total_cmp(&cost[b]))
        .unwrap_or(0)
}

/// The reference of one furi from its takes (the first take first): the chosen take,
/// holding the others and, with two or more, their band.
fn with_band(mut takes: Vec<Reference>, choice: TakeChoice) -> Reference {
    if takes.len() < 2 {
        return takes.remove(0);
    }
    let chosen = match choice {
        TakeChoice::First | TakeChoice::Barycenter => 0,
        TakeChoice::Medoid => medoid(&takes),
    };
    let mut reference = takes.remove(chosen);
    let aligned: Vec<(Vec<(usize, usize)>, &Reference)> = takes
        .iter()
        .filter_map(|t| aligned_onto(&reference, t).map(|(path, _)| (path, t)))
        .collect();
    let others: Vec<AlignedTake> = aligned
        .iter()
        .map(|(path, t)| AlignedTake {
            angles: &t.prepared.angles,
            path: path.clone(),
            rate: t.rate(),
            duration: t.duration(),
        })
        .collect();
    let band = Band::build(
        &reference.prepared.angles,
        reference.span,
        reference.rate(),
        reference.duration(),
        &others,
    );
    reference.band = Some(Arc::new(band));
    if choice == TakeChoice::Barycenter {
        reference.barycenter = barycenter_of(&reference, &takes).map(Arc::new);
    }
    reference.takes = takes;
    reference
}

/// The takes' barycenter in the first take's own feature set (the one a session
/// with every marker matches in), at its rate.
fn barycenter_of(
    first: &Reference,
    others: &[Reference],
) -> Option<(FeatureSet, features::Features)> {
    let body = &first.prepared.body;
    let set = FeatureSet::common(body, body);
    let own = features::compute_range(body, &set, first.span.range());
    let more: Vec<features::Features> = others
        .iter()
        .filter(|t| FeatureSet::common(body, &t.prepared.body) == set)
        .map(|t| {
            features::compute_range(&t.prepared.body, &set, t.span.range()).resampled(first.rate())
        })
        .collect();
    let all: Vec<&features::Features> = std::iter::once(&own).chain(&more).collect();
    crate::matching::barycenter::barycenter(&all).map(|b| (set, b))
}
