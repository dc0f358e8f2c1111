//! Finding an adapter and opening a device, with wgpu's asynchronous errors made synchronous:
//! error scopes around each call, waits bounded in time, and a device-lost record instead of a
//! panic or a hang.
//!
//! A device the engine opened itself gets a device-lost callback and an uncaptured-error handler.
//! A device a host app hands over ([`Context::from_device`]) gets neither: wgpu keeps one of each
//! per device, and setting ours would replace the host's. There the engine relies on error scopes
//! alone, and device loss is the host's to notice (its callback fires; our calls then fail with
//! the validation errors of a lost device).

use std::sync::{Arc, Mutex};
#[cfg(not(target_arch = "wasm32"))]
use std::time::Duration;

use crate::error::{Error, Result};

/// Which adapter to use.
#[derive(Clone, Debug, Default)]
pub struct AdapterChoice {
    /// Backends to look at; `None`: those of `WGPU_BACKEND`, else all.
    pub backends: Option<wgpu::Backends>,
    /// Take the first adapter whose name contains this (case-insensitive).
    pub name: Option<String>,
}

/// Limits to open the device with below the adapter's own, to test how the engine does on a
/// smaller device (`None`: what the adapter offers).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DeviceCaps {
    pub max_storage_buffers_per_shader_stage: Option<u32>,
}

/// The device features the engine can use where the adapter offers them (subgroup reductions:
/// [`Reductions`](super::variant::Reductions)); none is required.
pub const OPTIONAL_FEATURES: wgpu::Features = wgpu::Features::SUBGROUP;

/// An open device with its queue and what we know of the adapter.
pub struct Context {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// The device's limits (the adapter's, lowered by [`DeviceCaps`]).
    pub limits: wgpu::Limits,
    /// The adapter's downlevel flags (`None` on a host's device: its adapter is the host's).
    pub downlevel: Option<wgpu::DownlevelFlags>,
    /// Why the device was lost, once it was: a lost device never comes back.
    lost: Arc<Mutex<Option<String>>>,
    uncaptured: Arc<Mutex<Option<String>>>,
    /// Whether the device came from a host app (then its callbacks are the host's).
    hosted: bool,
}

/// What a bounded wait found.
#[derive(Debug)]
#[cfg(not(target_arch = "wasm32"))]
pub enum WaitError {
    /// The GPU had not finished when the time was up.
    Timeout(Duration),
    /// The device was lost or the wait failed (the message says which).
    Failed(crate::error::Error),
}

/// Keeps Mesa's Vulkan device-select layer quiet on a machine with no desktop session (a server,
/// a container, a service): without `XDG_RUNTIME_DIR` it tries to reach a Wayland display at every
/// adapter probe and prints `error: XDG_RUNTIME_DIR is invalid or not set in the environment.`,
/// twice per command, which reads as a failure. With no session there is no display for it to
/// choose a GPU by, so the layer is turned off (`NODEVICE_SELECT=1`, its documented switch) unless
/// the user set that variable; the engine picks adapters itself either way. It changes this
/// process's environment: call it at the start of `main`, before any thread starts.
#[cfg(not(target_arch = "wasm32"))]
pub fn quiet_headless_vulkan() {
    let session = std::env::var_os("XDG_RUNTIME_DIR")
        .map(std::path::PathBuf::from)
        .is_some_and(|d| d.is_absolute() && d.is_dir());
    if !session && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn instance(backends: Option<wgpu::Backends>) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    if let Some(b) = backends {
        desc.backends = b;
    }
    wgpu::Instance::new(desc)
}

/// Every adapter wgpu finds for `backends` (`None`: `WGPU_BACKEND` or all). Native only: it
/// blocks (the browser gives one adapter, awaited).
#[cfg(not(target_arch = "wasm32"))]
pub fn list_adapters(backends: Option<wgpu::Backends>) -> Vec<wgpu::AdapterInfo> {
    let inst = instance(backends);
    let b = backends.unwrap_or_else(|| wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()));
    pollster::block_on(inst.enumerate_adapters(b))
        .iter()
        .map(|a| a.get_info())
        .collect()
}

impl Context {
    /// Opens the chosen adapter with its own limits (so the largest workgroup memory it offers is
    /// available to the planner), lowered by `caps`. Native only (it blocks).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(choice: &AdapterChoice, caps: &DeviceCaps) -> Result<Context> {
        let inst = instance(choice.backends);
        let b = choice
            .backends
            .unwrap_or_else(|| wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()));
        let adapters = pollster::block_on(inst.enumerate_adapters(b));
        let adapter = match &choice.name {
            Some(n) => {
                let n = n.to_lowercase();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&n))
                    .ok_or_else(|| Error::Gpu(format!("no GPU adapter named like `{n}` (see `ascent info`)")))?
            }
            None => pollster::block_on(inst.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                apply_limit_buckets: false,
            }))
            .map_err(|e| Error::Gpu(format!("no GPU adapter found ({e}); on Linux without a GPU install Mesa (mesa-vulkan-drivers or libgl1-mesa-dri)")))?,
        };
        let info = adapter.get_info();
        let downlevel = Some(adapter.get_downlevel_capabilities().flags);
        let mut limits = adapter.limits();
        if let Some(n) = caps.max_storage_buffers_per_shader_stage {
            limits.max_storage_buffers_per_shader_stage =
                n.min(limits.max_storage_buffers_per_shader_stage);
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ascent"),
            // The optional features the engine can use, when offered: asking costs nothing,
            // and the engine options then decide whether a path uses them.
            required_features: adapter.features() & OPTIONAL_FEATURES,
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::default(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| {
            Error::Gpu(format!(
                "cannot open a device on adapter `{}`: {e}",
                info.name
            ))
        })?;
        let lost = Arc::new(Mutex::new(None));
        let record = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            let mut r = record.lock().unwrap_or_else(|p| p.into_inner());
            r.get_or_insert_with(|| match message.as_str() {
                "" => format!("{reason:?}"),
                m => format!("{reason:?}: {m}"),
            });
        });
        let uncaptured = Arc::new(Mutex::new(None));
        let slot = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            let mut s = slot.lock().unwrap_or_else(|p| p.into_inner());
            s.get_or_insert_with(|| e.to_string());
        }));
        Ok(Context {
            device,
            queue,
            info,
            limits,
            downlevel,
            lost,
            uncaptured,
            hosted: false,
        })
    }

    /// Wraps a device a host app opened, without touching its callbacks. The limits are the
    /// device's own (what the host requested), lowered by `caps`.
    pub fn from_device(device: wgpu::Device, queue: wgpu::Queue, caps: &DeviceCaps) -> Context {
        let info = device.adapter_info();
        let mut limits = device.limits();
        if let Some(n) = caps.max_storage_buffers_per_shader_stage {
            limits.max_storage_buffers_per_shader_stage =
                n.min(limits.max_storage_buffers_per_shader_stage);
        }
        Context {
            device,
            queue,
            info,
            limits,
            downlevel: None,
            lost: Arc::new(Mutex::new(None)),
            uncaptured: Arc::new(Mutex::new(None)),
            hosted: true,
        }
    }

    /// Whether the device belongs to a host app ([`Context::from_device`]).
    pub fn hosted(&self) -> bool {
        self.hosted
    }

    /// Runs `f` inside validation and out-of-memory error scopes and reports what they caught.
    ///
    /// In the browser nothing may block, so the scopes are popped by a spawned task that records
    /// what they caught: the error is then reported by the next call's [`Context::check_alive`].
    #[cfg(target_arch = "wasm32")]
    pub fn checked<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        self.check_alive()?;
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let v = f();
        // Popped here, in reverse order of the pushes (WebGPU requires it); only awaited later.
        let (validation, oom) = (validation.pop(), oom.pop());
        let (slot, what, name) = (
            self.uncaptured.clone(),
            what.to_string(),
            self.info.name.clone(),
        );
        wasm_bindgen_futures::spawn_local(async move {
            let e = validation.await.or(oom.await);
            if let Some(e) = e {
                let mut s = slot.lock().unwrap_or_else(|p| p.into_inner());
                s.get_or_insert_with(|| format!("{what} failed on `{name}`: {e}"));
            }
        });
        Ok(v)
    }

    /// Runs `f` inside validation and out-of-memory error scopes and reports what they caught.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn checked<T>(&self, what: &str, f: impl FnOnce() -> T) -> Result<T> {
        self.check_alive()?;
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let v = f();
        let verr = pollster::block_on(validation.pop());
        let merr = pollster::block_on(oom.pop());
        if let Some(e) = verr.or(merr) {
            // On a lost device every call fails, and the loss is the error to report; wgpu only
            // records a loss (runs the lost callback) when the device is polled.
            let _ = self.device.poll(wgpu::PollType::Poll);
            self.check_alive()?;
            return Err(Error::Gpu(format!(
                "{what} failed on `{}`: {e}",
                self.info.name
            )));
        }
        self.check_alive()?;
        Ok(v)
    }

    /// Why the device was lost, if it was.
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }

    /// Waits at most `timeout` for the submitted work (and its buffer-mapping callbacks).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn wait(&self, timeout: Duration) -> std::result::Result<(), WaitError> {
        let r = self.device.poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: Some(timeout),
        });
        // A lost device is the cause to report, whatever the poll says.
        self.check_alive().map_err(WaitError::Failed)?;
        match r {
            Ok(_) => Ok(()),
            Err(wgpu::PollError::Timeout) => Err(WaitError::Timeout(timeout)),
            Err(e) => Err(WaitError::Failed(Error::Gpu(format!(
                "waiting for the GPU `{}` failed: {e}",
                self.info.name
            )))),
        }
    }

    /// An error if the device was lost or reported an error outside any scope.
    pub fn check_alive(&self) -> Result<()> {
        if let Some(why) = self.lost() {
            return Err(Error::Gpu(format!(
                "the GPU device `{}` was lost ({why}); a lost device never comes back: build a new Engine",
                self.info.name
            )));
        }
        let slot = self
            .uncaptured
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take();
        if let Some(e) = slot {
            return Err(Error::Gpu(format!(
                "GPU error on `{}`: {e}",
                self.info.name
            )));
        }
        Ok(())
    }
}
