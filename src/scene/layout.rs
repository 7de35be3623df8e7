//! A default layout: the SDK's blueprint, and the view properties its Rust builder has no setter
//! for (a time series' legend and y range, a text log's columns). Rerun keeps a view's property
//! as an archetype at `view/<id>/<archetype>` in the blueprint store, which is where its Python SDK
//! logs them; the logging thread logs these there, into the same store, before activating it.

use rerun::blueprint::{Blueprint, ContainerLike};
use rerun::{Archetype, AsComponents, SerializedComponentBatch};

/// One property of one view, ready to be logged into the blueprint store.
#[derive(Debug)]
pub struct ViewProperty {
    /// `view/<id>/<archetype>`.
    pub entity_path: String,
    /// The archetype's components.
    pub batches: Vec<SerializedComponentBatch>,
}

/// What a recording is sent to open with.
#[derive(Debug)]
pub struct Layout {
    /// The containers and views, as the SDK builds them.
    pub blueprint: Blueprint,
    /// What the SDK's builder cannot set on them.
    pub view_properties: Vec<ViewProperty>,
}

/// The properties gathered while the views are built.
#[derive(Debug, Default)]
pub(super) struct Properties(Vec<ViewProperty>);

impl Properties {
    /// `view` with `property` set on it (a container is returned as it is: only views have them).
    pub fn set<A: Archetype + AsComponents>(
        &mut self,
        view: impl Into<ContainerLike>,
        property: &A,
    ) -> ContainerLike {
        let view = view.into();
        if let ContainerLike::View(v) = &view {
            self.0.push(ViewProperty {
                entity_path: format!("{}/{}", v.blueprint_path(), A::name().short_name()),
                batches: property.as_serialized_batches(),
            });
        }
        view
    }

    pub fn layout(self, blueprint: Blueprint) -> Layout {
        Layout { blueprint, view_properties: self.0 }
    }
}
