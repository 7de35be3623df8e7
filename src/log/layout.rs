//! Sends a recording's layout: the SDK's blueprint, with the view properties it has no builder
//! for logged into the same blueprint store, then activated once, whole.

use anyhow::Context as _;
use rerun::RecordingStream;
use rerun::blueprint::BlueprintActivation;
use rerun::log::LogMsg;

use crate::scene::Layout;

/// The SDK's own blueprint timeline, on which a blueprint's parts are logged.
const BLUEPRINT_TIMELINE: &str = "blueprint";

pub(super) fn send_layout(
    rec: &RecordingStream,
    layout: Layout,
    application_id: &'static str,
) -> anyhow::Result<()> {
    // The SDK writes the blueprint to a stream of its own: caught in memory, it gives the store's
    // messages and the activation that must come after everything else.
    let (capture, captured) = rerun::RecordingStreamBuilder::new(application_id)
        .memory()
        .context("cannot build the recording's layout")?;
    layout
        .blueprint
        .send(&capture, BlueprintActivation { make_active: true, make_default: true })
        .context("cannot build the recording's layout")?;
    let mut blueprint = Vec::new();
    let mut activation = None;
    for msg in captured.take() {
        match msg {
            LogMsg::BlueprintActivationCommand(cmd) => activation = Some(cmd),
            msg if msg.store_id().is_blueprint() => blueprint.push(msg),
            _ => {}
        }
    }
    let (Some(activation), Some(store)) = (activation, blueprint.first().map(|m| m.store_id().clone()))
    else {
        anyhow::bail!("the SDK sent no blueprint for the recording's layout");
    };
    let (properties, logged) = rerun::RecordingStreamBuilder::new(application_id)
        .recording_id(store.recording_id().clone())
        .blueprint()
        .memory()
        .context("cannot build the recording's layout")?;
    properties.set_time_sequence(BLUEPRINT_TIMELINE, 0);
    for p in layout.view_properties {
        properties
            .log_serialized_batches(p.entity_path.as_str(), false, p.batches)
            .with_context(|| format!("cannot set the layout's {}", p.entity_path))?;
    }
    blueprint.extend(logged.take().into_iter().filter(|m| matches!(m, LogMsg::ArrowMsg(..))));
    rec.send_blueprint(blueprint, activation);
    Ok(())
}
