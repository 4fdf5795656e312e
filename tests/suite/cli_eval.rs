//! `furi eval` and `furi compare` as a user runs them on the samples.

use crate::util::*;

#[test]
fn eval_json_reports_errors_and_presence() {
    let v = json_of(furi().arg("eval").arg(samples()).arg("--json"));
    let overall = &v["overall"];
    for key in [
        "presence_precision",
        "presence_recall",
        "median_abs_boundary_error_s",
        "max_abs_boundary_error_s",
        "mean_signed_start_error_s",
        "mean_abs_start_error_s",
        "mean_signed_end_error_s",
        "mean_abs_end_error_s",
        "mean_signed_duration_error_pct",
        "mean_iou",
    ] {
        assert!(overall[key].is_number(), "{key}");
    }
    assert_eq!(overall["presence_recall"], 1.0);
    let instances = v["instances"].as_array().unwrap();
    // The left-out furi is not among the true ones; the repeated one is there twice.
    let left_out = instances
        .iter()
        .filter(|i| i["session"] == "sessions/fuji_musume/s2_take3.csv")
        .count();
    assert_eq!(left_out, 2);
    let repeated = instances
        .iter()
        .filter(|i| {
            i["session"] == "sessions/haru_no_umi/s3_take3.csv" && i["name"] == "02_tsukimi"
        })
        .count();
    assert_eq!(repeated, 2);
    assert!(v["per_furi"].as_object().unwrap().len() == 6);
}

#[test]
fn the_anchored_criterion_is_available_for_comparison() {
    let v = json_of(
        furi()
            .args(["eval", "--criterion", "anchored", "--json"])
            .arg(samples()),
    );
    assert_eq!(v["criterion"], "anchored");
    assert!(v["overall"]["hits"].as_u64().unwrap() > 0);
}

#[test]
fn compare_two_takes_of_one_student() {
    let s = samples();
    let v = json_of(
        furi()
            .arg("compare")
            .arg(s.join("sessions/fuji_musume/s1_take1.csv"))
            .arg(s.join("sessions/fuji_musume/s1_take2.csv"))
            .arg("--teacher")
            .arg(s.join("teacher/fuji_musume"))
            .arg("--json"),
    );
    let takes = v.as_array().unwrap();
    assert_eq!(takes.len(), 3);
    for t in takes {
        // Two takes of one student are closer to each other than a perfect mismatch.
        let score = t["score"].as_f64().unwrap();
        assert!(score > 0.0 && score <= 100.0, "{score}");
        assert!(t["angle_rms_deg"].as_f64().unwrap() < 20.0);
    }
}
