//! The body: a waist marker hidden while the other two are seen put back, the waist
//! frame of every frame (METHOD eqs 3-8), the bone angles of Table 1, the features
//! the matching compares, and where a movement leaves rest.

pub mod angles;
pub mod body_frame;
pub mod features;
pub mod holds;
pub mod onset;
pub mod waist_fill;
