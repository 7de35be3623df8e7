//! Reads back the `.rrd` files the program writes, with Rerun's own decoder.

use std::collections::BTreeSet;
use std::path::Path;

use rerun::ComponentIdentifier;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};

pub struct Rrd {
    /// The recording's chunks (the blueprint's are kept apart).
    pub chunks: Vec<Chunk>,
    pub blueprint_chunks: Vec<Chunk>,
}

impl Rrd {
    pub fn read(path: &Path) -> Rrd {
        let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut chunks = Vec::new();
        let mut blueprint_chunks = Vec::new();
        for msg in DecoderApp::decode_eager(std::io::BufReader::new(file)).expect("an rrd file") {
            let msg = msg.unwrap_or_else(|e| panic!("{}: decoding failed: {e}", path.display()));
            if let LogMsg::ArrowMsg(store, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
                if store.is_blueprint() {
                    blueprint_chunks.push(chunk);
                } else {
                    chunks.push(chunk);
                }
            }
        }
        Rrd { chunks, blueprint_chunks }
    }

    /// The names of the blueprint's views and containers (the titles a user sees).
    pub fn blueprint_names(&self) -> BTreeSet<String> {
        use re_sdk_types::blueprint::archetypes::{ContainerBlueprint, ViewBlueprint};
        let components =
            [ViewBlueprint::descriptor_display_name(), ContainerBlueprint::descriptor_display_name()];
        self.blueprint_chunks
            .iter()
            .flat_map(|chunk| {
                components.iter().flat_map(move |d| {
                    chunk.iter_component::<rerun::components::Name>(d.component).flat_map(|v| v.to_vec())
                })
            })
            .map(|name| name.to_string())
            .collect()
    }

    pub fn entity_paths(&self) -> BTreeSet<String> {
        self.chunks.iter().map(|c| c.entity_path().to_string()).collect()
    }

    pub fn timelines(&self) -> BTreeSet<String> {
        self.chunks.iter().flat_map(|c| c.timelines().keys().map(|t| t.to_string())).collect()
    }

    fn of(&self, entity: &str) -> impl Iterator<Item = &Chunk> {
        let entity = entity.to_string();
        self.chunks.iter().filter(move |c| c.entity_path().to_string() == entity)
    }

    /// `(time, values)` of a component at an entity on a timeline, sorted by time.
    pub fn rows<C: rerun::Component + Clone>(
        &self,
        entity: &str,
        timeline: &'static str,
        component: ComponentIdentifier,
    ) -> Vec<(i64, Vec<C>)> {
        let mut rows = Vec::new();
        let timeline_name: rerun::TimelineName = timeline.into();
        // Rows logged on other timelines only (or static) are not on this one.
        for chunk in self.of(entity).filter(|c| c.timelines().contains_key(&timeline_name)) {
            let times: Vec<i64> =
                chunk.iter_component_indices(timeline_name, component).map(|(t, _)| t.as_i64()).collect();
            let values: Vec<Vec<C>> = chunk.iter_component::<C>(component).map(|v| v.to_vec()).collect();
            assert_eq!(times.len(), values.len(), "{entity}: one time per row on {timeline}");
            rows.extend(times.into_iter().zip(values));
        }
        rows.sort_by_key(|r| r.0);
        rows
    }

    /// The values of a component logged static at an entity.
    pub fn static_values<C: rerun::Component + Clone>(
        &self,
        entity: &str,
        component: ComponentIdentifier,
    ) -> Vec<C> {
        self.of(entity)
            .filter(|c| c.is_static())
            .flat_map(|c| c.iter_component::<C>(component).flat_map(|v| v.to_vec()).collect::<Vec<C>>())
            .collect()
    }

    pub fn scalars(&self, entity: &str, timeline: &'static str) -> Vec<(i64, f64)> {
        self.series(entity, timeline, 0)
    }

    /// One series of an entity whose rows hold several scalars (e.g. best, mean, worst).
    pub fn series(&self, entity: &str, timeline: &'static str, instance: usize) -> Vec<(i64, f64)> {
        self.rows::<rerun::components::Scalar>(
            entity,
            timeline,
            rerun::Scalars::descriptor_scalars().component,
        )
        .into_iter()
        .map(|(t, v)| (t, v[instance].0.0))
        .collect()
    }

    /// Centres of a replay's robot body (Ellipses2D) per step, in view coordinates (y down).
    pub fn body_centers(&self, entity: &str) -> Vec<(i64, [f32; 2])> {
        self.rows::<rerun::components::Position2D>(
            entity,
            "step",
            rerun::Ellipses2D::descriptor_centers().component,
        )
        .into_iter()
        .map(|(t, v)| (t, v[0].0.0))
        .collect()
    }

    /// `(time, state)` of a state timeline's lane (`StateChange`), sorted by time.
    pub fn states(&self, entity: &str, timeline: &'static str) -> Vec<(i64, String)> {
        self.rows::<rerun::components::Text>(
            entity,
            timeline,
            rerun::StateChange::descriptor_state().component,
        )
        .into_iter()
        .map(|(t, v)| (t, v[0].0.to_string()))
        .collect()
    }

    pub fn texts(&self, entity: &str, timeline: &'static str) -> Vec<(i64, String)> {
        self.rows::<rerun::components::Text>(entity, timeline, rerun::TextLog::descriptor_text().component)
            .into_iter()
            .map(|(t, v)| (t, v[0].0.to_string()))
            .collect()
    }
}

/// A recording the tests made, copied where `.ci/run` verifies it with the real viewer's
/// `rerun rrd verify`.
pub fn keep_for_ci(path: &Path, name: &str) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("recordings-to-verify");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(path, dir.join(format!("{name}.rrd"))).unwrap();
}

/// A float tensor's values, in row-major order.
pub fn tensor_f32(t: &rerun::components::TensorData) -> Vec<f32> {
    match &t.0.buffer {
        rerun::datatypes::TensorBuffer::F32(values) => values.to_vec(),
        other => panic!("an f32 tensor, not {other:?}"),
    }
}
