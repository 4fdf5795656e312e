//! Bad inputs: BVH.

use super::*;

const BVH_SKELETON: &str = "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n\tJOINT Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 10 0\n\t\t}\n\t}\n}\n";

#[test]
fn bvh_without_motion_or_frame_time() {
    let dir = TempDir::new().unwrap();
    let path = write(&dir, "nomotion.bvh", BVH_SKELETON);
    fails(
        &info(&path),
        "nomotion.bvh",
        "no MOTION line after the hierarchy",
    );
    let path = write(
        &dir,
        "notime.bvh",
        format!("{BVH_SKELETON}MOTION\nFrames: 1\n0 0 0 0 0 0 0 0 0\n"),
    );
    fails(
        &info(&path),
        "notime.bvh",
        "no 'Frame Time:' line after MOTION",
    );
    let path = write(
        &dir,
        "zerotime.bvh",
        format!("{BVH_SKELETON}MOTION\nFrames: 1\nFrame Time: 0\n"),
    );
    fails(
        &info(&path),
        "zerotime.bvh",
        "Frame Time '0' is not a positive number of seconds",
    );
}

#[test]
fn bvh_a_motion_line_with_too_few_values_or_a_word() {
    let dir = TempDir::new().unwrap();
    let motion = "MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0\n";
    let path = write(&dir, "short.bvh", format!("{BVH_SKELETON}{motion}"));
    fails(
        &info(&path),
        "short.bvh",
        "line 20: 8 values, the hierarchy has 9 channels",
    );
    let motion = "MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 x 0 0 0 0 0\n";
    let path = write(&dir, "word.bvh", format!("{BVH_SKELETON}{motion}"));
    fails(&info(&path), "word.bvh", "line 20: 'x' is not a number");
}

#[test]
fn bvh_a_hierarchy_cut_short_or_misspelt() {
    let dir = TempDir::new().unwrap();
    let cut = BVH_SKELETON.replace("\t}\n}\n", "");
    let path = write(
        &dir,
        "cut.bvh",
        format!("{cut}MOTION\nFrames: 1\nFrame Time: 0.01\n0\n"),
    );
    fails(&info(&path), "cut.bvh", "the hierarchy ends before MOTION");
    let bad = BVH_SKELETON.replace(
        "Zrotation Xrotation Yrotation\n\t\tEnd",
        "Zrotation Xrotation Wrotation\n\t\tEnd",
    );
    let path = write(
        &dir,
        "channel.bvh",
        format!("{bad}MOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n"),
    );
    fails(
        &info(&path),
        "channel.bvh",
        "joint 'Spine': unknown channel 'Wrotation'",
    );
    let deep = format!(
        "HIERARCHY\nROOT a\n{}{}",
        "{ OFFSET 0 0 0 CHANNELS 0 JOINT a\n".repeat(600),
        "}\n".repeat(600)
    );
    let path = write(
        &dir,
        "deep.bvh",
        format!("{deep}MOTION\nFrames: 1\nFrame Time: 0.01\n\n"),
    );
    fails(&info(&path), "deep.bvh", "the hierarchy is deeper than 512");
}

#[test]
fn bvh_frames_that_disagree_and_an_unknown_naming_are_warnings() {
    let dir = TempDir::new().unwrap();
    let motion = "MOTION\nFrames: 5\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n";
    let path = write(&dir, "frames.bvh", format!("{BVH_SKELETON}{motion}"));
    let out = info(&path);
    warns(&out, "header Frames is 5 but the file holds 2 frames");
    warns(&out, "joint naming not one furi knows");
    // Analysed, the missing waist is then the marker set's error.
    fails(&analyze(&path), "frames.bvh", "marker set");
}
