//! `/scene`: every ship's hull outline to scale, as `foxglove.SceneUpdate`.
//!
//! Each ship is one scene entity in its own frame (`ship/{id}`, placed by `/tf`), so it is
//! drawn once and then moves with its frame (`frame_locked`). The outline is the model's
//! length and beam: a parallel body with a pointed bow, filled, edged and labelled with
//! the ship's id, centred on the model's origin. The scene is re-sent whenever the fleet
//! changes and at least every second, so a viewer that seeks into the middle of a
//! recording (or joins a live session late) still gets every hull.

use std::collections::HashMap;

use serde::Serialize;

use super::foxglove::Time;
use super::tf::{Quaternion, ShipFrame, Vector3};

/// A ship's outline dimensions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hull {
    pub length_m: f64,
    pub beam_m: f64,
}

/// Hull dimensions by model id; a model that is not known is drawn 10 m × 2 m.
#[derive(Debug, Clone, Default)]
pub struct Hulls(pub HashMap<String, Hull>);

impl Hulls {
    pub fn get(&self, model: &str) -> Hull {
        self.0.get(model).copied().unwrap_or(Hull {
            length_m: 10.0,
            beam_m: 2.0,
        })
    }
}

#[derive(Serialize)]
struct Duration {
    sec: i64,
    nsec: u32,
}

#[derive(Serialize)]
struct Color {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

#[derive(Serialize)]
struct Pose {
    position: Vector3,
    orientation: Quaternion,
}

impl Pose {
    fn at(z: f64) -> Self {
        Pose {
            position: Vector3 { x: 0.0, y: 0.0, z },
            orientation: Quaternion::IDENTITY,
        }
    }
}

#[derive(Serialize)]
struct KeyValuePair<'a> {
    key: &'static str,
    value: &'a str,
}

#[derive(Serialize)]
struct Line {
    /// 1 = LINE_LOOP.
    r#type: u8,
    pose: Pose,
    thickness: f64,
    scale_invariant: bool,
    points: Vec<Vector3>,
    color: Color,
    colors: [Color; 0],
    indices: [u32; 0],
}

#[derive(Serialize)]
struct Triangles {
    pose: Pose,
    /// A triangle list: every three points make one.
    points: Vec<Vector3>,
    color: Color,
    colors: [Color; 0],
    indices: [u32; 0],
}

#[derive(Serialize)]
struct Text<'a> {
    pose: Pose,
    billboard: bool,
    font_size: f64,
    scale_invariant: bool,
    color: Color,
    text: &'a str,
}

#[derive(Serialize)]
struct Entity<'a> {
    timestamp: Time,
    frame_id: ShipFrame<'a>,
    id: &'a str,
    lifetime: Duration,
    frame_locked: bool,
    metadata: [KeyValuePair<'a>; 1],
    arrows: [(); 0],
    cubes: [(); 0],
    spheres: [(); 0],
    cylinders: [(); 0],
    lines: [Line; 1],
    triangles: [Triangles; 1],
    texts: [Text<'a>; 1],
    models: [(); 0],
}

#[derive(Serialize)]
struct Deletion<'a> {
    timestamp: Time,
    /// 0 = MATCHING_ID.
    r#type: u8,
    id: &'a str,
}

/// A `foxglove.SceneUpdate`.
#[derive(Serialize)]
pub struct SceneUpdate<'a> {
    deletions: Vec<Deletion<'a>>,
    entities: Vec<Entity<'a>>,
}

/// The outline in the ship frame (x forward, y to port), stern first, counter-clockwise.
fn outline(hull: Hull) -> [(f64, f64); 5] {
    let (l, b) = (hull.length_m / 2.0, hull.beam_m / 2.0);
    // The bow's taper starts 0.3 L before the stem: a recognisable ship shape at any zoom.
    let shoulder = l - 0.3 * hull.length_m;
    [(-l, -b), (shoulder, -b), (l, 0.0), (shoulder, b), (-l, b)]
}

fn point((x, y): (f64, f64), z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

fn entity<'a>(id: &'a str, model: &'a str, hull: Hull, time: u64) -> Entity<'a> {
    let corners = outline(hull);
    let [s_starboard, sh_starboard, bow, sh_port, s_port] = corners;
    // Three triangles fill the pentagon: a fan from the stern's starboard corner.
    let fill = [
        s_starboard,
        sh_starboard,
        sh_port,
        s_starboard,
        sh_port,
        s_port,
        sh_starboard,
        bow,
        sh_port,
    ];
    Entity {
        timestamp: Time::from_ns(time),
        frame_id: ShipFrame(id),
        id,
        lifetime: Duration { sec: 0, nsec: 0 },
        frame_locked: true,
        metadata: [KeyValuePair {
            key: "model",
            value: model,
        }],
        arrows: [],
        cubes: [],
        spheres: [],
        cylinders: [],
        lines: [Line {
            r#type: 1,
            pose: Pose::at(0.0),
            thickness: 2.0,
            scale_invariant: true,
            points: corners.iter().map(|&c| point(c, 0.0)).collect(),
            color: Color {
                r: 0.1,
                g: 0.1,
                b: 0.1,
                a: 1.0,
            },
            colors: [],
            indices: [],
        }],
        triangles: [Triangles {
            pose: Pose::at(0.0),
            points: fill.iter().map(|&c| point(c, 0.0)).collect(),
            color: Color {
                r: 1.0,
                g: 0.55,
                b: 0.0,
                a: 0.8,
            },
            colors: [],
            indices: [],
        }],
        texts: [Text {
            pose: Pose::at(hull.beam_m),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: Color {
                r: 1.0,
                g: 1.0,
                b: 1.0,
                a: 1.0,
            },
            text: id,
        }],
        models: [],
    }
}

impl<'a> SceneUpdate<'a> {
    /// The hulls of `ships` (id, model) and the deletion of `removed`, at `time` (ns).
    pub fn new(
        ships: impl Iterator<Item = (&'a str, &'a str)>,
        removed: impl Iterator<Item = &'a str>,
        hulls: &Hulls,
        time: u64,
    ) -> Self {
        SceneUpdate {
            deletions: removed
                .map(|id| Deletion {
                    timestamp: Time::from_ns(time),
                    r#type: 0,
                    id,
                })
                .collect(),
            entities: ships
                .map(|(id, model)| entity(id, model, hulls.get(model), time))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use serde_json::Value;

    use super::*;

    #[test]
    fn the_outline_is_to_scale() {
        let hulls = Hulls(HashMap::from([(
            "kvlcc2".to_owned(),
            Hull {
                length_m: 320.0,
                beam_m: 58.0,
            },
        )]));
        let v: Value = serde_json::to_value(SceneUpdate::new(
            [("a", "kvlcc2")].into_iter(),
            ["gone"].into_iter(),
            &hulls,
            5,
        ))
        .unwrap();
        let e = &v["entities"][0];
        assert_eq!(e["frame_id"], "ship/a");
        assert_eq!(e["frame_locked"], true);
        let xs: Vec<f64> = e["lines"][0]["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["x"].as_f64().unwrap())
            .collect();
        let ys: Vec<f64> = e["lines"][0]["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["y"].as_f64().unwrap())
            .collect();
        let span = |v: &[f64]| {
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        assert_eq!(span(&xs), 320.0);
        assert_eq!(span(&ys), 58.0);
        assert_eq!(e["triangles"][0]["points"].as_array().unwrap().len(), 9);
        assert_eq!(v["deletions"][0]["id"], "gone");
    }
}
