//! CPU twins of the WGSL kernels: literal f32 ports that read and write the same
//! [`crate::layout`] structs, one file per shader with the same name. They exist to check the
//! GPU bit for bit-ish (parity tests) and to debug kernels without a GPU; the f64 reference in
//! [`crate::gsi`] and [`crate::aero`] stays the authority.
//!
//! | shader | entry point | twin | status |
//! |---|---|---|---|
//! | `shaders/panel_forces.wgsl` | `panel_forces` | [`panel_forces::panel_forces`] | present |
//! | `shaders/panel_forces.wgsl` | `reduce_sums` | [`panel_forces::reduce_sums`] | present |
//! | `shaders/shadow_map.wgsl` | `shadow_map` (3 passes) | [`shadow_map::shadow_map`] | present |
//! | `shaders/raytrace.wgsl` | `ray_shadow` | [`raytrace::shadow_panel`] (per panel) | present |
//! | `shaders/raytrace.wgsl` | `tpmc` | [`raytrace::tpmc`] | present |
#![expect(
    clippy::needless_range_loop,
    reason = "keeps the twins easy to compare with the shaders"
)]

pub mod panel_forces;
pub mod raytrace;
pub mod shadow_map;
