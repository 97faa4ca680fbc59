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
use nalgebra::DVector;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Why the live stream could not start.
#[derive(Debug, thiserror::Error)]
#[error("--live: the live stream could not start on 127.0.0.1:{port}: {reason}")]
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
        let failed = |e: foxglove::FoxgloveError| LiveError {
            port,
            reason: format!("a channel could not be made: {e}"),
        };
        let mut channels = std::collections::BTreeMap::new();
        for plant in plants {
            let tf = json_channel(
                &context,
                &format!("/{plant}/tf"),
                "foxglove.FrameTransforms",
            );
            let signals = json_channel(&context, &format!("/{plant}/signals"), "mobman.Signals");
            channels.insert(
                plant.to_string(),
                (tf.map_err(failed)?, signals.map_err(failed)?),
            );
        }
        let sink = LiveSink {
            _context: context,
            data: Data::new(&model),
            q: model.neutral(),
            model,
            channels,
            plant: None,
        };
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

/// The channels of the plant being run, and where its row holds what they need.
struct PlantChannels {
    tf: Arc<RawChannel>,
    signals: Arc<RawChannel>,
    prefix: String,
    columns: Vec<String>,
    /// The model's coordinates' columns (none: the log lacks one, so no transforms).
    coordinates: Option<Vec<usize>>,
    time: Option<usize>,
}

/// A plant's `/p/tf` and `/p/signals` channels.
type TfAndSignals = (Arc<RawChannel>, Arc<RawChannel>);

struct LiveSink {
    /// The context the channels and the server share (held for the stream's life).
    _context: Arc<Context>,
    model: Model,
    data: Data,
    /// The configuration of the row being sent (reused: nothing is allocated per row for it).
    q: DVector<f64>,
    /// Each plant's channels, advertised when the server started.
    channels: std::collections::BTreeMap<String, TfAndSignals>,
    plant: Option<PlantChannels>,
}

/// A JSON channel of the schema `name` on `topic` in `context`.
fn json_channel(
    context: &Arc<Context>,
    topic: &str,
    name: &str,
) -> Result<Arc<RawChannel>, foxglove::FoxgloveError> {
    ChannelBuilder::new(topic)
        .message_encoding("json")
        .schema(Schema::new(
            name,
            "jsonschema",
            super::mcap::json_schema(name),
        ))
        .context(context)
        .build_raw()
}

impl RowObserver for LiveSink {
    fn start(&mut self, plant: &str, columns: &[String]) {
        let coordinates = (self.model.coordinate_names.iter())
            .map(|n| columns.iter().position(|c| c == n))
            .collect();
        // Every plant of the run was advertised at the start (`LiveStream::start`).
        self.plant = (self.channels.get(plant).cloned()).map(|(tf, signals)| PlantChannels {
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
        let meta = PartialMetadata::with_log_time(super::mcap::nanoseconds(t));
        if let Some(coordinates) = p.coordinates.as_ref().filter(|_| p.tf.has_sinks()) {
            for (q, &c) in self.q.iter_mut().zip(coordinates) {
                *q = row[c];
            }
            forward_kinematics(&self.model, &mut self.data, &self.q);
            let message =
                super::mcap::frame_transforms(&self.model, &self.data.world, &p.prefix, t);
            p.tf.log_with_meta(message.to_string().as_bytes(), meta);
        }
        if p.signals.has_sinks() {
            let message = super::mcap::signals_message(&p.columns, row, t);
            p.signals
                .log_with_meta(message.to_string().as_bytes(), meta);
        }
    }
}
