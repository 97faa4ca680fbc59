//! `mobman export DIR --mcap`: a run folder (or a multi-plant run's) as one MCAP file, what
//! Foxglove and Rerun open: the robot, its transforms, joint states and every logged signal,
//! scrubbed in time (docs/cli.md, "MCAP").
//!
//! Messages are JSON with Foxglove's schema names (`foxglove.FrameTransforms`,
//! `foxglove.PoseInFrame`, `foxglove.SceneUpdate`, `foxglove.Log`), so its 3D, plot and log
//! panels read them. Per plant `p`, every row of the log gives:
//!
//! - `/p/tf`: every link frame's pose in the world (`world` → `p/<frame>`), from the model's
//!   forward kinematics at the logged coordinates, with the Rapier plant's measured tilt and
//!   height where its log has them (as `mobman view` draws it): at a planar plant's rows they are
//!   `mobman pose`'s link frames at that row's `q`;
//! - `/p/joint_states`: every joint's position, rate and (for a driven joint) torque;
//! - `/p/platform/pose` and `/p/platform/twist`: the platform's pose and its world rates;
//! - `/p/signals`: every column of the log by name (the ground reactions, the stability margin,
//!   the controller's signals; NaN as `null`), for the plot panel;
//!
//! and once: `/p/robot_description` (the URDF text, as ROS's `robot_description`), `/p/log`
//! (each model violation and the failure as a log message at its time), `/scene` (the ground
//! plane and each plant's supports at the start). The file also attaches `robot.urdf` and every
//! mesh it resolved. Time 0 is the run's start (Foxglove shows it as 1970-01-01).

use super::poses::RunPoses;
use super::PlotError;
use crate::log::{FileError, SignalKind};
use crate::model::{Data, Model};
use crate::simulation::RunRecord;
use crate::spatial::Placement;
use nalgebra::{Matrix3, UnitQuaternion};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// What an export wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct McapStats {
    /// Messages written.
    pub messages: u64,
    /// The file's size, bytes.
    pub bytes: u64,
    /// The runs (plants) in it.
    pub runs: usize,
}

/// Writes the runs of `dir` (itself, or a multi-plant run's plant folders) into `out`.
pub fn export_mcap(dir: &Path, out: &Path) -> Result<McapStats, PlotError> {
    export_mcap_runs(&super::run_dirs(dir)?, out)
}

/// [`export_mcap`] of the given run folders.
pub fn export_mcap_runs(dirs: &[PathBuf], out: &Path) -> Result<McapStats, PlotError> {
    let (temporary, file) = crate::log::TemporaryFile::beside(out)?;
    let bad = |e: mcap::McapError| PlotError::File(FileError::new(out, e));
    let options = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .profile("")
        .library(format!("mobman {}", crate::simulation::manifest::VERSION));
    let mut writer = options
        .create(std::io::BufWriter::with_capacity(1 << 16, file))
        .map_err(bad)?;
    let mut messages = 0u64;
    let mut scene = Vec::new();
    let mut attached = std::collections::BTreeSet::new();
    for dir in dirs {
        let record = RunRecord::read(dir)?;
        let plant = record.summary.plant.clone();
        messages += write_run(&mut writer, &record, dir, &plant, out, &mut scene)?;
        if let Some(provenance) = record.provenance.as_deref() {
            if attached.insert("robot.urdf".to_string()) {
                attach(
                    &mut writer,
                    "robot.urdf",
                    "application/xml",
                    provenance.urdf.as_bytes(),
                )
                .map_err(bad)?;
            }
            for (name, path) in &provenance.meshes {
                if attached.insert(name.clone()) {
                    let limit = crate::safety::files::MAX_MESH_BYTES;
                    let bytes = crate::safety::files::read_bytes(path, limit, "a mesh")
                        .map_err(|e| PlotError::File(FileError::new(path, e)))?;
                    attach(&mut writer, name, "application/octet-stream", &bytes).map_err(bad)?;
                }
            }
        }
    }
    let scene_channel = channel(&mut writer, "/scene", "foxglove.SceneUpdate").map_err(bad)?;
    let ground = json!({
        "id": "ground", "frame_id": "world", "timestamp": stamp(0.0), "lifetime": stamp(0.0),
        "frame_locked": false, "metadata": [], "arrows": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": [],
        "cubes": [{"pose": pose_json([0.0, 0.0, -0.005], [0.0, 0.0, 0.0, 1.0]),
                   "size": {"x": 20.0, "y": 20.0, "z": 0.01},
                   "color": {"r": 0.6, "g": 0.6, "b": 0.6, "a": 0.5}}],
    });
    let mut entities = vec![ground];
    entities.extend(scene);
    let update = json!({"deletions": [], "entities": entities});
    write(&mut writer, scene_channel, 0, 0.0, &update).map_err(bad)?;
    messages += 1;
    writer.finish().map_err(bad)?;
    let inner = writer.into_inner();
    let file = inner
        .into_inner()
        .map_err(|e| PlotError::File(FileError::new(out, e.error().to_string())))?;
    file.sync_all()
        .map_err(|e| PlotError::File(FileError::new(out, e)))?;
    drop(file);
    // Read back before it replaces anything: a file that does not decode is never kept. (The
    // check reads the file whole; one past its bound is kept as the writer finished it.)
    let bytes = std::fs::metadata(temporary.path()).map_or(0, |m| m.len());
    if bytes <= MAX_CHECKED_BYTES {
        let checked = check_mcap(temporary.path())?;
        if checked.messages != messages {
            return Err(PlotError::File(FileError::new(
                out,
                format!("wrote {messages} messages, read back {}", checked.messages),
            )));
        }
    }
    temporary.keep(out)?;
    Ok(McapStats {
        messages,
        bytes,
        runs: dirs.len(),
    })
}

/// A Foxglove timestamp of `t` seconds after the run's start.
pub(super) fn stamp(t: f64) -> Value {
    let ns = nanoseconds(t);
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

/// `t` seconds after the run's start, in nanoseconds (the messages' log time).
pub(super) fn nanoseconds(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// A minimal JSON Schema of the schema `name` (Foxglove reads the name).
pub(super) fn json_schema(name: &str) -> Vec<u8> {
    json!({"title": name, "type": "object"})
        .to_string()
        .into_bytes()
}

/// `foxglove.FrameTransforms` at `t`: every frame of `model` from the body poses `world`,
/// `world` → `plant/<frame>`.
pub(super) fn frame_transforms(model: &Model, world: &[Placement], plant: &str, t: f64) -> Value {
    let transforms: Vec<Value> = (model.frames.iter())
        .map(|f| {
            let x = world[f.body].compose(&f.placement);
            let q = quaternion(&x.rotation);
            json!({
                "timestamp": stamp(t), "parent_frame_id": "world",
                "child_frame_id": format!("{plant}/{}", f.name),
                "translation": {"x": x.translation.x, "y": x.translation.y, "z": x.translation.z},
                "rotation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
            })
        })
        .collect();
    json!({"transforms": transforms})
}

/// `mobman.Signals` at `t`: every column of a row by name (NaN and ±∞ as `null`).
pub(super) fn signals_message(columns: &[String], row: &[f64], t: f64) -> Value {
    let mut all = serde_json::Map::with_capacity(row.len() + 1);
    all.insert("timestamp".into(), stamp(t));
    for (name, &x) in columns.iter().zip(row) {
        all.insert(name.clone(), number(x));
    }
    Value::Object(all)
}

fn pose_json(p: [f64; 3], q: [f64; 4]) -> Value {
    json!({"position": {"x": p[0], "y": p[1], "z": p[2]},
           "orientation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]}})
}

/// A JSON number, or `null` for a value JSON cannot hold (NaN, ±∞).
fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// The quaternion `[x, y, z, w]` of a rotation matrix.
fn quaternion(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_matrix(r);
    [q.i, q.j, q.k, q.w]
}

/// A JSON channel of schema `name` (its schema a minimal JSON Schema: Foxglove reads the name).
fn channel<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    topic: &str,
    name: &str,
) -> mcap::McapResult<u16> {
    let id = w.add_schema(name, "jsonschema", &json_schema(name))?;
    w.add_channel(id, topic, "json", &BTreeMap::new())
}

fn write<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    channel: u16,
    sequence: u32,
    t: f64,
    message: &Value,
) -> mcap::McapResult<()> {
    let ns = nanoseconds(t);
    let header = mcap::records::MessageHeader {
        channel_id: channel,
        sequence,
        log_time: ns,
        publish_time: ns,
    };
    w.write_to_known_channel(&header, message.to_string().as_bytes())
}

fn attach<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    name: &str,
    media_type: &str,
    data: &[u8],
) -> mcap::McapResult<()> {
    w.attach(&mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: name.to_string(),
        media_type: media_type.to_string(),
        data: std::borrow::Cow::Borrowed(data),
    })
}

/// One run's topics (into the file `out`); its supports go into `scene`. Returns the messages
/// written.
fn write_run<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    record: &RunRecord,
    dir: &Path,
    plant: &str,
    out: &Path,
    scene: &mut Vec<Value>,
) -> Result<u64, PlotError> {
    let description = record.description()?;
    let model = Model::new(&description);
    let log = &record.log;
    let poses = RunPoses::new(&model, log, &record.schema).map_err(|e| PlotError::Unusable {
        dir: dir.display().to_string(),
        what: e.to_string(),
    })?;
    let m = |e: mcap::McapError| PlotError::File(FileError::new(out, e));
    let count = write_messages(w, record, plant, &model, &poses).map_err(m)?;
    // The supports where the robot starts, on the ground.
    let mut data = Data::new(&model);
    let start = poses.at(&model, &mut data, log, 0)[crate::model::PLATFORM_BODY];
    let supports = crate::stability::Supports::of(&description, &model);
    let spheres: Vec<Value> = (supports.points.iter())
        .map(|s| {
            let p = start.rotation * nalgebra::Vector3::new(s.x, s.y, 0.0) + start.translation;
            json!({"pose": pose_json([p.x, p.y, 0.0], [0.0, 0.0, 0.0, 1.0]),
                   "size": {"x": 0.02, "y": 0.02, "z": 0.02},
                   "color": {"r": 1.0, "g": 0.5, "b": 0.0, "a": 1.0}})
        })
        .collect();
    scene.push(json!({
        "id": format!("{plant}/supports"), "frame_id": "world",
        "timestamp": stamp(0.0), "lifetime": stamp(0.0), "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "cylinders": [], "lines": [], "triangles": [], "texts": [],
        "models": [], "spheres": spheres,
    }));
    Ok(count)
}

/// The messages of one run.
fn write_messages<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    record: &RunRecord,
    plant: &str,
    model: &Model,
    poses: &RunPoses,
) -> mcap::McapResult<u64> {
    let log = &record.log;
    let dir = &record.dir;
    let time = record.schema.index_of(&SignalKind::Time);
    let column = |name: &str| log.column_index(name);
    let tf = channel(w, &format!("/{plant}/tf"), "foxglove.FrameTransforms")?;
    let joints = channel(w, &format!("/{plant}/joint_states"), "mobman.JointState")?;
    let pose = channel(
        w,
        &format!("/{plant}/platform/pose"),
        "foxglove.PoseInFrame",
    )?;
    let twist = channel(w, &format!("/{plant}/platform/twist"), "mobman.Twist")?;
    let signals = channel(w, &format!("/{plant}/signals"), "mobman.Signals")?;
    let robot = channel(w, &format!("/{plant}/robot_description"), "std_msgs/String")?;
    let events = channel(w, &format!("/{plant}/log"), "foxglove.Log")?;
    let mut count = 0u64;
    if let Some(provenance) = record.provenance.as_deref() {
        write(w, robot, 0, 0.0, &json!({"data": &*provenance.urdf}))?;
        count += 1;
    }
    // Joints: the coordinates after the platform's three.
    let joint_names: Vec<&String> = model.coordinate_names.iter().skip(3).collect();
    let joint_columns: Vec<[Option<usize>; 3]> = (joint_names.iter())
        .map(|n| {
            [
                column(n),
                column(&format!("{n}_rate")),
                column(&format!("tau_{n}")),
            ]
        })
        .collect();
    let rates = ["base_x_rate", "base_y_rate", "base_yaw_rate"].map(column);
    let mut data = Data::new(model);
    for (k, row) in log.rows.iter().enumerate() {
        let t = time.map_or(k as f64, |c| row[c]);
        let sequence = k as u32;
        let world = poses.at(model, &mut data, log, k);
        write(
            w,
            tf,
            sequence,
            t,
            &frame_transforms(model, world, plant, t),
        )?;
        let root = world[crate::model::PLATFORM_BODY];
        let p = [root.translation.x, root.translation.y, root.translation.z];
        let message = json!({"timestamp": stamp(t), "frame_id": "world",
                             "pose": pose_json(p, quaternion(&root.rotation))});
        write(w, pose, sequence, t, &message)?;
        let value = |c: Option<usize>| c.map_or(Value::Null, |c| number(row[c]));
        let message = json!({"timestamp": stamp(t),
            "linear": {"x": value(rates[0]), "y": value(rates[1]), "z": 0.0},
            "angular": {"x": 0.0, "y": 0.0, "z": value(rates[2])}});
        write(w, twist, sequence, t, &message)?;
        let message = json!({
            "timestamp": stamp(t),
            "name": joint_names,
            "position": joint_columns.iter().map(|c| value(c[0])).collect::<Vec<_>>(),
            "velocity": joint_columns.iter().map(|c| value(c[1])).collect::<Vec<_>>(),
            "effort": joint_columns.iter().map(|c| value(c[2])).collect::<Vec<_>>(),
        });
        write(w, joints, sequence, t, &message)?;
        let message = signals_message(&log.columns, row, t);
        write(w, signals, sequence, t, &message)?;
        count += 5;
    }
    let summary = &record.summary;
    let happened = summary
        .model_violations
        .iter()
        .map(|f| (f, 3))
        .chain(summary.failure.iter().map(|f| (f, 4)));
    for (k, (failure, level)) in happened.enumerate() {
        let message = json!({"timestamp": stamp(failure.time()), "level": level,
                             "message": failure.to_string(), "name": format!("mobman {plant}"),
                             "file": dir.display().to_string(), "line": 0});
        write(w, events, k as u32, failure.time(), &message)?;
        count += 1;
    }
    Ok(count)
}

/// The most bytes [`check_mcap`] reads (the log budget's size).
pub const MAX_CHECKED_BYTES: u64 = 1 << 31;

/// Reads an MCAP file whole and checks it: its records, chunks (their CRCs) and summary decode,
/// and every message is JSON. Returns its message count and size. A truncated or corrupted file
/// is refused with what is wrong. `mobman export` checks the file it wrote this way.
pub fn check_mcap(path: &Path) -> Result<McapStats, PlotError> {
    let bad = |what: &dyn std::fmt::Display| {
        PlotError::File(FileError::new(
            path,
            format!("not a readable MCAP file: {what}"),
        ))
    };
    let bytes = crate::safety::files::read_bytes(path, MAX_CHECKED_BYTES, "an MCAP file")
        .map_err(|e| PlotError::File(FileError::new(path, e)))?;
    let summary = mcap::Summary::read(&bytes)
        .map_err(|e| bad(&e))?
        .ok_or_else(|| bad(&"it has no summary section (the file was cut short?)"))?;
    let mut messages = 0u64;
    let mut topics = std::collections::BTreeSet::new();
    for message in mcap::MessageStream::new(&bytes).map_err(|e| bad(&e))? {
        let message = message.map_err(|e| bad(&e))?;
        serde_json::from_slice::<Value>(&message.data).map_err(|e| {
            bad(&format!(
                "a message on {} is not JSON: {e}",
                message.channel.topic
            ))
        })?;
        topics.insert(message.channel.topic.clone());
        messages += 1;
    }
    let counted = summary.stats.as_ref().map(|s| s.message_count);
    if counted.is_some_and(|c| c != messages) {
        return Err(bad(&format!(
            "its summary counts {} messages, its chunks hold {messages}",
            counted.unwrap_or(0)
        )));
    }
    let runs = topics.iter().filter(|t| t.ends_with("/tf")).count();
    Ok(McapStats {
        messages,
        bytes: bytes.len() as u64,
        runs,
    })
}
