//! The default layouts sent with each recording: the paper's figure for an evolution run (fitness
//! curves, behaviour before and after evolution side by side), one world view for a replay, every
//! individual of a generation in one view, and a test's lives environment by environment.

use re_sdk_types::blueprint::archetypes::{PlotLegend, ScalarAxis, TextLogColumns, VisualBounds2D};
use re_sdk_types::datatypes::{Range1D, Range2D};
use rerun::blueprint::components::{Corner2D, PanelState};
use rerun::blueprint::datatypes::{TextLogColumn, TextLogColumnKind};
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintPanel, ContainerLike, GraphView, Horizontal, SelectionPanel,
    Spatial2DView, StateTimelineView, Tabs, TensorView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};

use super::layout::{Layout, Properties};
use super::paths::{self, life};
use super::replay::BEHAVIOUR_STATES;
use crate::spec::{EnvironmentSpec, Settings};
use crate::task::Panels;

/// The figure gets the window: side panels collapsed (one click opens them), the time panel on `step`.
fn with_panels(root: impl Into<ContainerLike>, properties: Properties) -> Layout {
    on_timeline(root, properties, paths::STEP)
}

/// [`with_panels`] with the time panel on `timeline`.
fn on_timeline(root: impl Into<ContainerLike>, properties: Properties, timeline: &str) -> Layout {
    let b = Blueprint::new(root)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(timeline).with_state(PanelState::Collapsed))
        .with_auto_views(false);
    properties.layout(b)
}

/// A time series whose legend sits top left: above a cumulative fitness's start and left of its
/// climb, where no line of it goes.
fn climbing(p: &mut Properties, view: TimeSeriesView) -> ContainerLike {
    p.set(view, &PlotLegend::new().with_corner(Corner2D::LeftTop))
}

/// A time series whose lines its title names: no legend to cover them.
fn named_in_title(p: &mut Properties, view: TimeSeriesView) -> ContainerLike {
    p.set(view, &PlotLegend::new().with_visible(false))
}

/// The events: the step, then each event's level and text; the entity last, where a narrow
/// panel cuts it rather than the text.
fn events(p: &mut Properties, view: TextLogView) -> ContainerLike {
    let columns = [TextLogColumnKind::LogLevel, TextLogColumnKind::Body, TextLogColumnKind::EntityPath]
        .map(|kind| TextLogColumn { kind, visible: true.into() });
    p.set(view, &TextLogColumns::new().with_text_log_columns(columns))
}

/// One world view: the static world under `world` (`""`: the recording's only one) and the robots
/// under `robots`.
fn world_view(world: &str, robots: &str, title: &str) -> Spatial2DView {
    let world = if world.is_empty() { "/world/**".to_string() } else { format!("/{world}/world/**") };
    Spatial2DView::new(title).with_origin("/").with_contents([
        format!("+ {world}"),
        format!("+ /{robots}/**"),
        format!("- /{robots}/**/{}", life::CONTROLLER),
    ])
}

/// The absolute path of a life's `part`.
fn at(label: &str, part: &str) -> String {
    format!("/{}", paths::of(label, part))
}

/// The modular task of the life `label`: the battery's level (0 to its capacity), and under it
/// the behaviour as a state timeline, a lane each for the task, the light and the floor.
fn battery_and_behaviour(p: &mut Properties, label: &str, title: &str, full_steps: usize) -> Vertical {
    let behaviour = StateTimelineView::new(format!("behaviour{title}"))
        .with_contents(BEHAVIOUR_STATES.map(|(part, ..)| format!("+ {}", at(label, part))));
    Vertical::new([battery(p, label, title, full_steps), behaviour.into()])
}

/// The modular task's battery level, on 0 to a full battery (`full_steps`).
fn battery(p: &mut Properties, label: &str, title: &str, full_steps: usize) -> ContainerLike {
    let battery = TimeSeriesView::new(format!("battery, steps left{title}"))
        .with_contents([format!("+ {}", at(label, life::BATTERY_LEVEL))]);
    let full = full_steps as f64;
    let battery = p.set(battery, &ScalarAxis::new().with_range([0.0, full * 1.05]).with_zoom_lock(true));
    p.set(battery, &PlotLegend::new().with_visible(false))
}

/// Sensor readings as bars on 0…1, named (S0…S7, L0…L7).
fn sensor_bars(label: &str, part: &str, title: &str) -> Spatial2DView {
    Spatial2DView::new(title).with_origin(format!("/{}", paths::bars_of(label, part)))
}

fn controller(label: &str, title: &str) -> GraphView {
    GraphView::new(title).with_origin(at(label, life::CONTROLLER))
}

/// The genome over generations, one tab (so that the tabs fit the default width): the heatmaps
/// (gene by generation) and beside them, on the `generation` timeline, the best's genes and the
/// summary series.
fn genome_tab(prefix: &str) -> ContainerLike {
    let heatmap =
        |what: &str, title: &str| TensorView::new(title).with_origin(format!("/{prefix}/heatmap/{what}"));
    let heatmaps = Vertical::new([
        heatmap("best", "best's genes (gene by generation)").into(),
        heatmap("mean", "population mean per gene").into(),
        heatmap("spread", "population spread per gene").into(),
    ]);
    let series = Vertical::new([
        BarChartView::new("best's genes (generation timeline)").with_origin(format!("/{prefix}/best")).into(),
        TimeSeriesView::new("diversity and spread").with_origin(format!("/{prefix}/summary")).into(),
    ]);
    Horizontal::new([heatmaps.into(), series.into()]).with_name("genome").into()
}

/// MAP-Elites' archive, first where the paper's fitness figure is: the grid on the generation
/// timeline (a tab per run of `series`, none: the lone run's); and the field's measures (the
/// QD-score, which grows with the cells, apart from the shares on 0..1), a panel of their own.
fn archive_tabs(
    p: &mut Properties,
    settings: &Settings,
    series: &[String],
) -> (Vec<ContainerLike>, ContainerLike) {
    let g = &settings.ga;
    let names: Vec<&str> = g.map_elites.descriptors.iter().map(|d| d.name()).collect();
    let cells: Vec<String> = g.map_elites.archive_cells.iter().map(usize::to_string).collect();
    let what = format!("{}, {} cells", names.join(" x "), cells.join(" x "));
    let runs: Vec<Option<&str>> =
        if series.is_empty() { vec![None] } else { series.iter().map(|s| Some(s.as_str())).collect() };
    let tabs: Vec<ContainerLike> = runs
        .iter()
        .map(|s| {
            let title = match s {
                None => format!("(d) archive: {what}"),
                Some(run) => format!("(d) {}'s archive: {what}", run.replace('_', " ")),
            };
            Spatial2DView::new(title).with_origin(format!("/{}", paths::archive_of(*s))).into()
        })
        .collect();
    let score = TimeSeriesView::new(format!(
        "QD-score (offset {}), on the generation timeline",
        g.map_elites.qd_score_offset
    ))
    .with_contents(runs.iter().map(|s| format!("+ /{}", paths::qd_of(*s).0)));
    let shares = TimeSeriesView::new("coverage, max and mean fitness of the archive")
        .with_contents(runs.iter().map(|s| format!("+ /{}", paths::qd_of(*s).1)));
    let legend = PlotLegend::new().with_corner(Corner2D::LeftTop);
    // No fixed range: the coverage is a share of 0..1, and a fitness may be below 0 (the maze's).
    let shares = p.set(shares, &legend);
    let score = if series.is_empty() { named_in_title(p, score) } else { climbing(p, score) };
    (tabs, Vertical::new([score, shares]).with_name("QD measures").into())
}

/// A world view of the arena `arena` framed whole, with a margin: what autoscaling to the robots'
/// paths and cones would crop.
fn framed(p: &mut Properties, view: Spatial2DView, arena: &crate::spec::ArenaSpec) -> ContainerLike {
    let (w, h) = (f64::from(arena.width_mm), f64::from(arena.height_mm));
    let bounds = Range2D { x_range: Range1D([-0.04 * w, 1.04 * w]), y_range: Range1D([-0.04 * h, 1.04 * h]) };
    p.set(view, &VisualBounds2D::new(bounds))
}

/// The final best's other lives when it was evaluated over several (`[evaluation]`): each one's
/// number, its world's prefix and its tab's title.
fn evaluation_lives(settings: &Settings, home: &EnvironmentSpec) -> Vec<(usize, String, String)> {
    let name = |source: &crate::spec::EnvironmentSource| match source {
        crate::spec::EnvironmentSource::Named(n) => n.clone(),
        crate::spec::EnvironmentSource::Inline(spec) => spec.name.clone(),
    };
    let e = &settings.evaluation;
    (1..e.lives_per_individual())
        .map(|k| {
            let env = k / e.lives;
            let (world, env_name) = match env.checked_sub(1).and_then(|i| e.environments.get(i)) {
                Some(source) => (paths::training_world(env), name(source)),
                None => (String::new(), home.name.clone()),
            };
            (k, world, format!("(c) life {k} ({env_name})"))
        })
        .collect()
}

/// Figure 8-11's layout: (a) fitness per generation, (b) the best before evolution, (c) after;
/// the controllers in tabs beside (a); below, the step-by-step fitness, the sensor readings and
/// the event log. `extra` are the labels of further replays (e.g. the best of every Nth
/// generation), shown as tabs; NSGA-II adds its population in objective space; the modular mode,
/// the battery, the behaviour and the light.
pub fn evolution_blueprint(
    extra: &[(String, String)],
    panels: &Panels,
    settings: &Settings,
    home: &EnvironmentSpec,
    series: &[String],
) -> Layout {
    let mut p = Properties::default();
    let arena = &home.arena;
    let pareto = settings.ga.algorithm.is_multi_objective();
    // Panel (b) says why it shows a robot spinning on the spot, where every random genome does.
    let before = if panels.first_best_spins {
        "(b) generation 0's best: every random genome spins"
    } else {
        "(b) best before evolution (generation 0)"
    };
    let mut curve_tabs: Vec<ContainerLike> = vec![
        Spatial2DView::new("(a) fitness").with_origin(format!("/{}", paths::FIGURE)).into(),
        TimeSeriesView::new("series").with_origin(format!("/{}", paths::FITNESS)).into(),
        genome_tab(paths::GENOME),
    ];
    if panels.wheel_plot {
        // Figure (a) is drawn on the paper's fitness, 0 to 1: a wheeled task's is its own.
        curve_tabs[0] = TimeSeriesView::new(format!("(a) fitness ({})", panels.fitness_words))
            .with_origin(format!("/{}", paths::FITNESS))
            .into();
        curve_tabs.remove(1);
    }
    if pareto {
        curve_tabs.push(Spatial2DView::new("Pareto").with_origin(format!("/{}", paths::PARETO)).into());
    }
    if settings.ga.algorithm.keeps_search() {
        let title =
            format!("{}'s search distribution, on the generation timeline", settings.ga.algorithm.title());
        curve_tabs.insert(1, TimeSeriesView::new(title).with_origin(format!("/{}", paths::SEARCH)).into());
    }
    let qd = settings.ga.algorithm == crate::spec::Algorithm::MapElites;
    let mut measures = None;
    if qd {
        let (archives, qd_measures) = archive_tabs(&mut p, settings, series);
        curve_tabs.splice(0..0, archives);
        measures = Some(qd_measures);
    }
    // The controllers get a large panel beside the two lives they drive, rather than a corner
    // where a hidden layer's weights cannot be read.
    curve_tabs.push(controller("after", "(c) net").into());
    curve_tabs.push(controller("before", "(b) net").into());
    let curves: ContainerLike = Tabs::new(curve_tabs).into();
    // Beside other tabs, a title short enough to leave them room.
    let after = if extra.is_empty() { "(c) best after evolution" } else { "(c) final best" };
    let before_view = framed(&mut p, world_view("", "before", before), arena);
    let mut after_tabs: Vec<ContainerLike> = vec![framed(&mut p, world_view("", "after", after), arena)];
    for (k, world, title) in evaluation_lives(settings, home) {
        after_tabs.push(framed(&mut p, world_view(&world, &paths::evaluation_life(k), &title), arena));
    }
    for (label, title) in extra {
        after_tabs.push(framed(&mut p, world_view("", label, title), arena));
    }
    let quality_diversity = measures.is_some();
    let top = match measures {
        // Quality-diversity shows what its archive holds: the elites' paths across it first, the
        // archive and its measures beside them; the best before and after (which, under a fitness
        // that only costs motion, may never move) behind the paths.
        Some(measures) => {
            let title = "(e) elites' paths: the best and a spread of cells";
            let elites = world_view("", paths::ELITES, title);
            // A wider margin round the arena, for the labels of paths that end at a wall.
            let (w, h) = (f64::from(arena.width_mm), f64::from(arena.height_mm));
            let bounds =
                Range2D { x_range: Range1D([-0.1 * w, 1.18 * w]), y_range: Range1D([-0.04 * h, 1.04 * h]) };
            let mut middle = vec![p.set(elites, &VisualBounds2D::new(bounds)), before_view];
            middle.extend(after_tabs);
            Horizontal::new([curves, Tabs::new(middle).into(), measures])
        }
        None => Horizontal::new([curves, before_view, Tabs::new(after_tabs).into()]),
    };
    if quality_diversity {
        // Quality-diversity's story is told generation by generation: the time panel on
        // `generation`, where the archive fills, its measures climb and the fitness per
        // generation runs (the lives before and after are on `step`, behind the elites' paths).
        let fitness = TimeSeriesView::new(format!("(a) fitness per generation ({})", panels.fitness_words))
            .with_origin(format!("/{}", paths::FITNESS));
        let bottom: Vec<ContainerLike> = vec![
            climbing(&mut p, fitness),
            events(&mut p, TextLogView::new("events").with_contents(["+ /**"])),
        ];
        let bottom = Horizontal::new(bottom).with_column_shares([1.0, 1.5]);
        let root = Vertical::new([top.into(), bottom.into()]).with_row_shares([3.0, 2.2]);
        return on_timeline(root, p, paths::GENERATION);
    }
    let fitness_per_step = format!("{} per step", panels.fitness_so_far);
    let mut bottom: Vec<ContainerLike> = vec![climbing(
        &mut p,
        TimeSeriesView::new(fitness_per_step)
            .with_contents(["before", "after"].map(|l| format!("+ {}", at(l, life::CUMULATIVE_FITNESS)))),
    )];
    if panels.wheel_plot {
        bottom.push(
            Tabs::new(["after", "before"].map(|l| -> ContainerLike {
                let title = format!("({}) wheel actions, -1 to 1", if l == "after" { "c" } else { "b" });
                let view =
                    TimeSeriesView::new(title).with_contents([format!("+ {}", at(l, super::maze::WHEELS))]);
                p.set(view, &ScalarAxis::new().with_range([-1.05, 1.05]).with_zoom_lock(true))
            }))
            .into(),
        );
    } else if let Some(battery_steps) = panels.battery_steps {
        bottom.push(battery_and_behaviour(&mut p, "after", " (c)", battery_steps).into());
        bottom.push(
            Tabs::new([
                sensor_bars("after", life::LIGHT, "(c) light").into(),
                sensor_bars("after", life::INPUTS, "(c) IR").into(),
            ])
            .into(),
        );
    } else {
        bottom.push(
            Tabs::new([
                sensor_bars("after", life::INPUTS, "(c) IR").into(),
                sensor_bars("before", life::INPUTS, "(b) IR").into(),
            ])
            .into(),
        );
    }
    bottom.push(events(&mut p, TextLogView::new("events").with_contents(["+ /**"])));
    // The events' text gets the most room; the bars need the least.
    let mut shares = vec![1.0; bottom.len()];
    shares[bottom.len() - 2] = 0.8;
    shares[bottom.len() - 1] = 1.5;
    let bottom = Horizontal::new(bottom).with_column_shares(shares);
    // The modular task's behaviour lanes need the height.
    let bottom_share = if panels.battery_steps.is_some() { 2.6 } else { 2.2 };
    with_panels(Vertical::new([top.into(), bottom.into()]).with_row_shares([3.0, bottom_share]), p)
}

/// One replay: its world view, under it its fitness over the steps and its readings; beside it
/// its controller, its net's sums, its outputs and action (and the modular task's behaviour) as
/// state lanes, and its events.
pub fn replay_blueprint(label: &str, title: &str, panels: &Panels) -> Layout {
    if panels.wheel_plot {
        return wheeled_replay_blueprint(label, title, panels);
    }
    let modular = panels.battery_steps.is_some();
    let mut p = Properties::default();
    // The action is the outputs' (the paper's table): their own lanes are in the tree.
    let mut lanes = vec![format!("+ {}", at(label, life::ACTION))];
    if panels.taken_lane {
        lanes.push(format!("+ {}", at(label, life::TAKEN)));
    }
    if modular {
        lanes.extend(BEHAVIOUR_STATES.map(|(part, ..)| format!("+ {}", at(label, part))));
    }
    let lanes_title = match (modular, panels.taken_lane) {
        (true, _) => "action and behaviour",
        (false, true) => "the net's action, and the robot's (taken)",
        (false, false) => "action (y1, y2 in the tree)",
    };
    let sums = TimeSeriesView::new("net sums: y1 orange, y2 purple")
        .with_contents([format!("+ {}", at(label, life::NET))]);
    // The step's increments (in the recording's tree) would fill the plot up to 1 under the curve.
    let fitness = named_in_title(
        &mut p,
        TimeSeriesView::new("cumulative fitness")
            .with_contents([format!("+ {}", at(label, life::CUMULATIVE_FITNESS))]),
    );
    let inputs = sensor_bars(label, life::INPUTS, "IR inputs S0…S7 (0 to 1)");
    let (scores, bars): (ContainerLike, ContainerLike) = if modular {
        let light = sensor_bars(label, life::LIGHT, "ambient light L0…L7 (0 to 1)");
        (
            Tabs::new([battery(&mut p, label, "", panels.battery_steps.unwrap_or_default()), fitness]).into(),
            Tabs::new([inputs.into(), light.into()]).into(),
        )
    } else {
        (fitness, inputs.into())
    };
    // Under the world, what its robot scores and senses; beside it, what its net does.
    let left = Vertical::new([
        world_view("", label, title).into(),
        Horizontal::new([scores, bars]).with_column_shares([1.3, 1.0]).into(),
    ])
    .with_row_shares([3.0, 1.0]);
    let lanes_share = if modular {
        1.7
    } else if panels.taken_lane {
        0.8
    } else {
        0.5
    };
    let right = Vertical::new([
        controller(label, "controller").into(),
        named_in_title(&mut p, sums),
        StateTimelineView::new(lanes_title).with_contents(lanes).into(),
        events(&mut p, TextLogView::new("events").with_contents(["+ /**"])),
    ])
    .with_row_shares([2.2, 0.6, lanes_share, 0.9]);
    with_panels(Horizontal::new([left.into(), right.into()]).with_column_shares([1.3, 1.0]), p)
}

/// A wheeled episode (the maze's): its world view (the lasers on the body), under it its fitness
/// so far and its wheel actions; beside it its policy as a graph and its events.
fn wheeled_replay_blueprint(label: &str, title: &str, panels: &Panels) -> Layout {
    let mut p = Properties::default();
    let fitness = named_in_title(
        &mut p,
        TimeSeriesView::new(format!("{} ({})", panels.fitness_so_far, panels.fitness_words))
            .with_contents([format!("+ {}", at(label, life::CUMULATIVE_FITNESS))]),
    );
    let wheels = TimeSeriesView::new("wheel actions, -1 to 1")
        .with_contents([format!("+ {}", at(label, super::maze::WHEELS))]);
    let wheels = p.set(wheels, &ScalarAxis::new().with_range([-1.05, 1.05]).with_zoom_lock(true));
    let left =
        Vertical::new([world_view("", label, title).into(), Horizontal::new([fitness, wheels]).into()])
            .with_row_shares([3.0, 1.0]);
    let right = Vertical::new([
        controller(label, "policy: lasers and bumpers, ReLU units, wheels").into(),
        events(&mut p, TextLogView::new("events").with_contents(["+ /**"])),
    ])
    .with_row_shares([2.2, 0.9]);
    with_panels(Horizontal::new([left.into(), right.into()]).with_column_shares([1.3, 1.0]), p)
}

/// Every individual of a generation (`labels`, best first): all robots in one world view with their
/// trails, without the bodies' action labels (a hundred would hide the arena), and their whole
/// paths in a second tab; beside it the summed fitness of the best, median and last ranks, the
/// best's controller and its inputs (or, for a wheeled task, its wheel actions; any other's are
/// one selection away in the tree), and the events (kills with their cause).
pub fn generation_blueprint(prefix: &str, title: &str, labels: &[String], panels: &Panels) -> Layout {
    let mut p = Properties::default();
    let best = labels.first().map_or(prefix, String::as_str);
    // Three curves whose legend hides little; every other individual's is in the recording's tree.
    let mut shown: Vec<&String> =
        [labels.first(), labels.get(labels.len() / 2), labels.last()].into_iter().flatten().collect();
    shown.dedup();
    // What the best senses or does: the IR bars, or a wheeled task's wheel actions.
    let readings: ContainerLike = if panels.wheel_plot {
        let wheels = TimeSeriesView::new("wheel actions of the best, -1 to 1")
            .with_contents([format!("+ {}", at(best, super::maze::WHEELS))]);
        p.set(wheels, &ScalarAxis::new().with_range([-1.05, 1.05]).with_zoom_lock(true))
    } else {
        sensor_bars(best, life::INPUTS, "IR inputs S0…S7 of the best").into()
    };
    let right = Vertical::new([
        climbing(
            &mut p,
            TimeSeriesView::new(format!("{}: best, median and last rank", panels.fitness_so_far))
                .with_contents(shown.iter().map(|l| format!("+ {}", at(l, life::CUMULATIVE_FITNESS)))),
        ),
        controller(best, "controller of the best").into(),
        readings,
        events(&mut p, TextLogView::new("events").with_contents(["+ /**"])),
    ])
    .with_row_shares([1.2, 1.6, 0.8, 1.0]);
    let no_labels = rerun::Ellipses2D::update_fields().with_show_labels(false);
    let world = world_view("", prefix, title).with_defaults(&no_labels);
    // The whole paths, a tab away: a hundred of them would hide the arena.
    let whole_paths = Spatial2DView::new("whole paths")
        .with_origin("/")
        .with_contents(["+ /world/**".to_string(), format!("+ /{}/**", paths::whole_path_of(prefix))]);
    let worlds = Tabs::new([world.into(), whole_paths.into()]);
    with_panels(Horizontal::new([worlds.into(), right.into()]).with_column_shares([1.6, 1.0]), p)
}

/// A test's lives: a tab per environment (its name, and the labels of the lives recorded in it)
/// with its world and every recorded life in it, their summed fitness (as the tasks name it,
/// `fitness_so_far`) and the events. `genomes` says which colour is whose (e.g. "best red, avoider
/// blue"), or is empty.
pub fn trials_blueprint(
    environments: &[(String, Vec<String>)],
    genomes: &str,
    fitness_so_far: &str,
) -> Layout {
    let mut p = Properties::default();
    let whose = if genomes.is_empty() { String::new() } else { format!(": {genomes}") };
    let mut tab = |(env, lives): &(String, Vec<String>)| -> ContainerLike {
        // A line per life: a legend of twenty would hide them. Hovering one names it.
        let fitness = p.set(
            TimeSeriesView::new(format!("{env}: {fitness_so_far}, a line per life"))
                .with_contents(lives.iter().map(|l| format!("+ {}", at(l, life::CUMULATIVE_FITNESS)))),
            &PlotLegend::new().with_visible(lives.len() <= 3),
        );
        let log = events(
            &mut p,
            TextLogView::new(format!("{env}: events")).with_contents([format!("+ /{env}/**")]),
        );
        Horizontal::new([
            // Twenty lives' action labels would pile up: their kills are in the events.
            world_view(env, &format!("{env}/lives"), &format!("{env}{whose}"))
                .with_defaults(&rerun::Points2D::update_fields().with_show_labels(false))
                .into(),
            Vertical::new([fitness, log]).into(),
        ])
        .with_column_shares([1.6, 1.0])
        .with_name(env.clone())
        .into()
    };
    let tabs: Vec<ContainerLike> = environments.iter().map(&mut tab).collect();
    with_panels(Tabs::new(tabs), p)
}
