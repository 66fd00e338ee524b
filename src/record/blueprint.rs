//! The viewer layout: the 3D scene beside the Qc and joint plots, opened on the step timeline.

use super::paths;
use super::recorder::STEP_TIMELINE;
use crate::model::VENDOR_VISUALS;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    Blueprint, BlueprintPanel, Horizontal, SelectionPanel, Spatial2DView, Spatial3DView, Tabs,
    TimePanel, TimeSeriesView, Vertical,
};

/// 3D scene | Qc, joints, grasp force, d | fingertip tactile images, physics plots; the side
/// panels and the time panel start collapsed (one click opens them).
///
/// The scene shows the vendor's meshes; the URDF's primitives of those links (what the
/// simulator collides with) are left out of it and can be added back in the viewer (the
/// view's entity list, `world/hand/<link>/primitives`).
pub fn blueprint() -> Blueprint {
    let mut contents = vec![format!("+ /{}/**", paths::WORLD)];
    contents.extend(
        VENDOR_VISUALS
            .iter()
            .map(|v| format!("- /{}/**", paths::link_primitives(v.link))),
    );
    let scene = Spatial3DView::new("hand and object")
        .with_origin(paths::WORLD)
        .with_contents(contents);
    let step_plots = Vertical::new([
        TimeSeriesView::new("Qc").with_origin("/step/qc").into(),
        TimeSeriesView::new("quality measures")
            .with_contents(["/step/quality", "/step/measures/**"])
            .into(),
        TimeSeriesView::new("joints (deg)")
            .with_origin("/step/joints_deg")
            .into(),
        TimeSeriesView::new("grasp force (N)")
            .with_contents(["/step/grasp_force_n", "/step/pad_force_n/**"])
            .into(),
        TimeSeriesView::new("d (mm)")
            .with_origin("/step/distance_mm")
            .into(),
    ]);
    let tactile = Horizontal::new([
        Spatial2DView::new("f1 fingertip")
            .with_origin(paths::TACTILE[0])
            .into(),
        Spatial2DView::new("f2 fingertip")
            .with_origin(paths::TACTILE[1])
            .into(),
    ]);
    let physics = Tabs::new([
        TimeSeriesView::new("pad forces (N)")
            .with_origin("/physics/pad_force_n")
            .into(),
        TimeSeriesView::new("joints vs targets (deg)")
            .with_origin("/physics/joints_deg")
            .into(),
        TimeSeriesView::new("object")
            .with_origin("/physics/object")
            .into(),
        TimeSeriesView::new("barycenters (mm)")
            .with_origin("/physics/cgx_mm")
            .into(),
        TimeSeriesView::new("solver force (N)")
            .with_origin("/physics/solver_force_n")
            .into(),
    ]);
    let side = Vertical::new([tactile.into(), physics.into()]);
    Blueprint::new(
        Horizontal::new([scene.into(), step_plots.into(), side.into()])
            .with_column_shares([2.0, 1.2, 1.0]),
    )
    .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
    .with_time_panel(
        TimePanel::new()
            .with_timeline(STEP_TIMELINE)
            .with_state(PanelState::Collapsed),
    )
}
