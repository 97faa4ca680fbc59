//! `mobman run --live`: the running simulation served to the Foxglove app on a local WebSocket
//! (the Foxglove SDK's server, its `foxglove.sdk.v1` protocol), so that the robot moves in its
//! 3D panel as the run goes (docs/cli.md, "A live stream").
//!
//! The server listens on the loopback (`127.0.0.1`) only, on the port given (`--live-port`;
//! 0: one the system chooses, printed). Per plant `p` it advertises `/p/tf` (every link frame's
//! pose in the world, `foxglove.FrameTransforms`, as `mobman export --mcap` writes them, from the
//! model's forward kinematics at the row's coordinates) and `/p/signals` (every column of the
//! log by name). A row is encoded only while a client is subscribed; with none the run loses
//! nothing. The messages' times are the run's (0 at its start). When the run ends the server
//! stops: a client that left, or never came, changes nothing of the run.

use crate::model::{forward_kinematics, Data, Model};
use crate::simulation::config::{RowObserver, RowObserverHandle};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};
use nalgebra::{DVector, UnitQuaternion};
use serde_json::{json, Value};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Why the live stream could not start.
#[derive(Debug, thiserror::Error)]
#[error("--live: the WebSocket server could not start on 127.0.0.1:{port}: {reason}")]
pub struct LiveError {
    /// The port asked for.
    pub port: u16,
    /// The server's message.
    pub reason: String,
}

/// Counts the subscriptions clients hold.
#[derive(Default)]
struct Subscriptions(AtomicUsize);

impl ServerListener for Subscriptions {
    fn on_subscribe(&self, _client: Client, _channel: ChannelView) {
        self.0.fetch_add(1, Ordering::SeqCst);
    }
    fn on_unsubscribe(&self, _client: Client, _channel: ChannelView) {
        let _ = (self.0).fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| n.checked_sub(1));
    }
}

/// A running live stream.
pub struct LiveStream {
    server: Option<foxglove::WebSocketServerHandle>,
    subscriptions: Arc<Subscriptions>,
    port: u16,
    sink: Arc<Mutex<LiveSink>>,
}

impl LiveStream {
    /// Starts the server on `127.0.0.1:port` for runs of `model`'s robot on `plants`, whose
    /// channels it advertises at once (a client can subscribe before the run starts).
    pub fn start(port: u16, model: Model, plants: &[&str]) -> Result<Self, LiveError> {
        let context = Context::new();
        let subscriptions = Arc::new(Subscriptions::default());
        let server = WebSocketServer::new()
            .name(format!("mobman {}", crate::simulation::manifest::VERSION))
            .bind("127.0.0.1", port)
            .context(&context)
            .listener(subscriptions.clone())
            .start_blocking()
            .map_err(|e| LiveError {
                port,
                reason: e.to_string(),
            })?;
        let port = server.port();
        let data = Data::new(&model);
        let mut sink = LiveSink {
            context,
            model,
            data,
            channels: Default::default(),
            plant: None,
        };
        for plant in plants {
            sink.channels_of(plant);
        }
        Ok(Self {
            server: Some(server),
            subscriptions,
            port,
            sink: Arc::new(Mutex::new(sink)),
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Waits until a client subscribes or `timeout` passes; whether one did.
    pub fn wait_for_client(&self, timeout: Duration) -> bool {
        let until = Instant::now() + timeout;
        loop {
            if self.subscriptions.0.load(Ordering::SeqCst) > 0 {
                return true;
            }
            if Instant::now() >= until || crate::simulation::interrupt::interrupted() {
                return false;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// The observer a scenario's runs tell their rows.
    pub fn observer(&self) -> RowObserverHandle {
        RowObserverHandle(self.sink.clone())
    }

    /// Stops the server (its clients are disconnected).
    pub fn stop(mut self) {
        if let Some(server) = self.server.take() {
            let _ = server.stop();
        }
    }
}

/// The channels of the plant being run.
struct PlantChannels {
    tf: Arc<RawChannel>,
    signals: Arc<RawChannel>,
    prefix: String,
    columns: Vec<String>,
    coordinates: Option<Vec<usize>>,
    time: Option<usize>,
}

/// A plant's `/p/tf` and `/p/signals` channels.
type TfAndSignals = (Arc<RawChannel>, Arc<RawChannel>);

struct LiveSink {
    context: Arc<Context>,
    model: Model,
    data: Data,
    /// Each plant's `/p/tf` and `/p/signals`.
    channels: std::collections::BTreeMap<String, Option<TfAndSignals>>,
    plant: Option<PlantChannels>,
}

impl LiveSink {
    /// `plant`'s channels, made the first time.
    fn channels_of(&mut self, plant: &str) -> Option<TfAndSignals> {
        let context = self.context.clone();
        (self.channels.entry(plant.to_string()))
            .or_insert_with(|| {
                let tf = json_channel(
                    &context,
                    &format!("/{plant}/tf"),
                    "foxglove.FrameTransforms",
                );
                let signals =
                    json_channel(&context, &format!("/{plant}/signals"), "mobman.Signals");
                tf.zip(signals)
            })
            .clone()
    }
}

fn json_channel(context: &Arc<Context>, topic: &str, schema: &str) -> Option<Arc<RawChannel>> {
    let data = json!({"title": schema, "type": "object"})
        .to_string()
        .into_bytes();
    ChannelBuilder::new(topic)
        .message_encoding("json")
        .schema(Schema::new(schema, "jsonschema", data))
        .context(context)
        .build_raw()
        .ok()
}

impl RowObserver for LiveSink {
    fn start(&mut self, plant: &str, columns: &[String]) {
        let channels = self.channels_of(plant);
        let coordinates = (self.model.coordinate_names.iter())
            .map(|n| columns.iter().position(|c| c == n))
            .collect();
        self.plant = channels.map(|(tf, signals)| PlantChannels {
            tf,
            signals,
            prefix: plant.to_string(),
            columns: columns.to_vec(),
            coordinates,
            time: columns.iter().position(|c| c == "t"),
        });
    }

    fn row(&mut self, row: &[f64]) {
        let Some(p) = &self.plant else { return };
        let t = p.time.map_or(0.0, |c| row[c]);
        let meta = PartialMetadata::with_log_time((t.max(0.0) * 1e9).round() as u64);
        let stamp = {
            let ns = (t.max(0.0) * 1e9).round() as u64;
            json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
        };
        if p.tf.has_sinks() {
            if let Some(coordinates) = &p.coordinates {
                let q =
                    DVector::from_iterator(coordinates.len(), coordinates.iter().map(|&c| row[c]));
                forward_kinematics(&self.model, &mut self.data, &q);
                let transforms: Vec<Value> = (self.model.frames.iter())
                    .map(|f| {
                        let x = self.data.world[f.body].compose(&f.placement);
                        let r = UnitQuaternion::from_matrix(&x.rotation);
                        json!({"timestamp": stamp, "parent_frame_id": "world",
                               "child_frame_id": format!("{}/{}", p.prefix, f.name),
                               "translation": {"x": x.translation.x, "y": x.translation.y, "z": x.translation.z},
                               "rotation": {"x": r.i, "y": r.j, "z": r.k, "w": r.w}})
                    })
                    .collect();
                let message = json!({"transforms": transforms}).to_string();
                p.tf.log_with_meta(message.as_bytes(), meta);
            }
        }
        if p.signals.has_sinks() {
            let mut all = serde_json::Map::with_capacity(row.len() + 1);
            all.insert("timestamp".into(), stamp);
            for (name, &x) in p.columns.iter().zip(row) {
                let value = serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number);
                all.insert(name.clone(), value);
            }
            p.signals
                .log_with_meta(Value::Object(all).to_string().as_bytes(), meta);
        }
    }
}
