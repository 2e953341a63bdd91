//! Runs the built Typst plugin in wasmi (the engine Typst uses), counting fuel.
//!
//! [`WasmPlugin`] is a host for `typst/maquette.wasm` as Typst is one: it
//! provides the two `typst_env` imports of the plugin protocol, keeps one
//! instance alive across calls (so a plugin-side cache behaves as in Typst),
//! and calls an exported function with byte arguments. Each call reports the
//! fuel it consumed — wasmi's instruction count, deterministic on a noisy
//! machine, which is what the benchmark compares — its wall time, and the
//! size of linear memory afterwards (memory never shrinks, so this is the
//! peak so far).

use std::fmt;
use std::time::{Duration, Instant};

use wasmi::{Caller, Engine, Extern, Instance, Linker, Memory, Module, Store, Val};

use crate::{Error, Result};

/// The fuel a call starts with, about 1.1·10¹²: more than ten times the
/// heaviest benchmark case ever measured (a 2000² bunny at `antialias: 4`,
/// 7.5·10¹⁰ before the renderer was optimised), so running out means a
/// runaway loop.
pub const FUEL_BUDGET: u64 = 1 << 40;

/// What the host keeps between the plugin's calls into `typst_env`.
#[derive(Default)]
struct HostState {
    /// The arguments of the call in progress, concatenated.
    args: Vec<u8>,
    /// What the plugin sent with `wasm_minimal_protocol_send_result_to_host`.
    output: Vec<u8>,
    /// A host function that could not do its job (a pointer out of bounds).
    fault: Option<String>,
    /// What each probe span of the call in progress (a `fuel-probe` build)
    /// cost, in order of first entry, and the open spans with their fuel
    /// and time at entry.
    spans: Vec<Span>,
    open: Vec<(String, u64, Instant)>,
    /// Fuel inside outermost spans (a nested span counted once).
    spanned: u64,
}

/// The built plugin, instantiated once, ready for calls.
pub struct WasmPlugin {
    store: Store<HostState>,
    instance: Instance,
    memory: Memory,
    /// Fuel metering on ([`WasmPlugin::load`]) or off, as Typst runs
    /// plugins ([`WasmPlugin::load_as_typst`]).
    metered: bool,
}

/// The result of one call and what it cost.
#[derive(Debug)]
pub struct Call {
    /// The bytes the plugin sent back, or why there are none.
    pub output: std::result::Result<Vec<u8>, CallError>,
    /// Fuel consumed by this call (wasmi's instruction-based count); 0 on
    /// a plugin loaded without metering ([`WasmPlugin::load_as_typst`]).
    pub fuel: u64,
    /// Wall time of this call.
    pub wall: Duration,
    /// Linear memory size after the call, in bytes.
    pub memory_bytes: usize,
    /// What each probe span (`parse`, `build`, each pass) cost, summed
    /// over tiles; empty unless the plugin is a `fuel-probe` build. A span
    /// inside another (`corner normals` in `build`) counts in both.
    pub spans: Vec<Span>,
    /// Fuel inside outermost spans: the rest of [`Call::fuel`] is outside
    /// every span.
    pub spanned: u64,
}

/// One probe span's cost over a call, summed over its entries (a pass
/// runs tile by tile).
#[derive(Clone, Debug, PartialEq)]
pub struct Span {
    pub name: String,
    pub fuel: u64,
    /// Wall time inside the span, the probe's host calls included (two a
    /// tile, well under a microsecond each).
    pub wall: Duration,
}

/// Why a call gave no bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CallError {
    /// The plugin returned 1: an error message, as Typst would show it.
    Errored(String),
    /// The plugin trapped (a panic, an out-of-bounds access, out of fuel):
    /// Typst would say "plugin panicked" without our message. Always a bug.
    Trapped(String),
    /// The plugin broke the protocol (bad return code, bad pointer, no UTF-8).
    Protocol(String),
}

impl fmt::Display for CallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CallError::Errored(msg) => write!(f, "plugin errored with: {msg}"),
            CallError::Trapped(msg) => write!(f, "plugin trapped: {msg}"),
            CallError::Protocol(msg) => write!(f, "plugin broke the protocol: {msg}"),
        }
    }
}

impl std::error::Error for CallError {}

impl Call {
    /// The output bytes, or the error as a message.
    pub fn into_result(self) -> Result<Vec<u8>> {
        self.output.map_err(|err| Error::new(err.to_string()))
    }
}

impl WasmPlugin {
    /// Compile and instantiate the plugin with fuel metering on. wasmi
    /// translates each function on its first call (its default, as in
    /// Typst), charging 7 fuel per byte of the function's body to that call.
    pub fn load(wasm: &[u8]) -> Result<WasmPlugin> {
        WasmPlugin::load_with(wasm, wasmi::CompilationMode::LazyTranslation, true)
    }

    /// As [`WasmPlugin::load`], but without fuel metering, as Typst runs
    /// plugins: what its calls' wall times are (metering adds a
    /// `ConsumeFuel` instruction to every region, about 5% of those run).
    /// Its calls report no fuel.
    pub fn load_as_typst(wasm: &[u8]) -> Result<WasmPlugin> {
        WasmPlugin::load_with(wasm, wasmi::CompilationMode::LazyTranslation, false)
    }

    /// As [`WasmPlugin::load`], but every function translated up front, so
    /// a call's fuel is execution only: the difference to a first call on
    /// a [`WasmPlugin::load`]ed plugin is the translation of the functions
    /// it ran.
    pub fn load_eager(wasm: &[u8]) -> Result<WasmPlugin> {
        WasmPlugin::load_with(wasm, wasmi::CompilationMode::Eager, true)
    }

    fn load_with(wasm: &[u8], mode: wasmi::CompilationMode, metered: bool) -> Result<WasmPlugin> {
        let engine = engine(mode, metered);
        let module = Module::new(&engine, wasm)
            .map_err(|err| Error::new(format!("the plugin is not a valid wasm module: {err}")))?;

        let mut linker = Linker::<HostState>::new(&engine);
        linker
            .func_wrap(
                "typst_env",
                "wasm_minimal_protocol_write_args_to_buffer",
                write_args_to_buffer,
            )
            .and_then(|l| {
                l.func_wrap(
                    "typst_env",
                    "wasm_minimal_protocol_send_result_to_host",
                    send_result_to_host,
                )
            })
            .and_then(|l| l.func_wrap("maquette_probe", "span", probe_span))
            .map_err(|err| Error::new(format!("cannot define the typst_env imports: {err}")))?;

        let mut store = Store::new(&engine, HostState::default());
        if metered {
            store
                .set_fuel(FUEL_BUDGET)
                .map_err(|err| Error::new(format!("cannot set fuel: {err}")))?;
        }
        let instance = linker
            .instantiate_and_start(&mut store, &module)
            .map_err(|err| Error::new(format!("cannot instantiate the plugin: {err}")))?;
        let memory = match instance.get_export(&store, "memory") {
            Some(Extern::Memory(memory)) => memory,
            _ => crate::bail!("the plugin does not export its memory"),
        };
        Ok(WasmPlugin {
            store,
            instance,
            memory,
            metered,
        })
    }

    /// Read and load a plugin file.
    pub fn load_file(path: impl AsRef<std::path::Path>) -> Result<WasmPlugin> {
        let path = path.as_ref();
        let wasm = std::fs::read(path)
            .map_err(|err| Error::new(format!("cannot read {}: {err}", path.display())))?;
        WasmPlugin::load(&wasm)
    }

    /// The names of the functions the plugin exports.
    pub fn functions(&self) -> Vec<String> {
        self.instance
            .exports(&self.store)
            .filter(|export| export.clone().into_func().is_some())
            .map(|export| export.name().to_string())
            .collect()
    }

    /// Call the exported function `name` with byte arguments, as Typst does.
    /// `Err` only if there is no such function or it has the wrong signature;
    /// the call's own failures are in [`Call::output`].
    pub fn call(&mut self, name: &str, args: &[&[u8]]) -> Result<Call> {
        let func = self
            .instance
            .get_func(&self.store, name)
            .ok_or_else(|| Error::new(format!("the plugin has no function {name:?}")))?;
        let ty = func.ty(&self.store);
        if ty.params().len() != args.len() || ty.results().len() != 1 {
            crate::bail!(
                "plugin function {name:?} takes {} arguments and returns {} values; called with {}",
                ty.params().len(),
                ty.results().len(),
                args.len()
            );
        }
        let mut lengths = Vec::with_capacity(args.len());
        for arg in args {
            let len = i32::try_from(arg.len()).map_err(|_| {
                Error::new(format!(
                    "an argument of {} bytes is too long for wasm32",
                    arg.len()
                ))
            })?;
            lengths.push(Val::I32(len));
        }

        let state = self.store.data_mut();
        state.args = args.concat();
        state.output.clear();
        state.fault = None;
        state.spans.clear();
        state.open.clear();
        state.spanned = 0;
        if self.metered {
            self.store
                .set_fuel(FUEL_BUDGET)
                .map_err(|err| Error::new(format!("cannot set fuel: {err}")))?;
        }

        let mut code = [Val::I32(-1)];
        let start = Instant::now();
        let outcome = func.call(&mut self.store, &lengths, &mut code);
        let wall = start.elapsed();
        let fuel = match self.metered {
            true => FUEL_BUDGET - self.store.get_fuel().unwrap_or(0),
            false => 0,
        };
        let memory_bytes = self.memory.data_size(&self.store);

        let state = self.store.data_mut();
        let output = std::mem::take(&mut state.output);
        let spans = std::mem::take(&mut state.spans);
        let spanned = state.spanned;
        let output = match (outcome, state.fault.take()) {
            (Err(trap), _) => Err(CallError::Trapped(trap.to_string())),
            (Ok(()), Some(fault)) => Err(CallError::Protocol(fault)),
            (Ok(()), None) => match &code[0] {
                Val::I32(0) => Ok(output),
                Val::I32(1) => match String::from_utf8(output) {
                    Ok(message) => Err(CallError::Errored(message)),
                    Err(_) => Err(CallError::Protocol("the error message is not UTF-8".into())),
                },
                other => Err(CallError::Protocol(format!(
                    "return code {other:?}, expected 0 or 1"
                ))),
            },
        };
        Ok(Call {
            output,
            fuel,
            wall,
            memory_bytes,
            spans,
            spanned,
        })
    }
}

/// The plugin asks for its arguments: copy them to `ptr` in its memory.
fn write_args_to_buffer(mut caller: Caller<'_, HostState>, ptr: u32) {
    let Some(Extern::Memory(memory)) = caller.get_export("memory") else {
        caller.data_mut().fault = Some("no exported memory".into());
        return;
    };
    let args = std::mem::take(&mut caller.data_mut().args);
    if memory.write(&mut caller, ptr as usize, &args).is_err() {
        caller.data_mut().fault = Some(format!(
            "arguments of {} bytes do not fit at {ptr:#x}",
            args.len()
        ));
    }
}

/// The plugin hands over its result: copy `len` bytes from `ptr`.
/// A `fuel-probe` plugin enters or leaves a span: book the fuel and the
/// time used since its entry. Spans of one name nest at most once (a pass
/// runs tile by tile).
fn probe_span(mut caller: Caller<'_, HostState>, ptr: u32, len: u32, enter: u32) {
    let fuel = caller.get_fuel().unwrap_or(0);
    let Some(Extern::Memory(memory)) = caller.get_export("memory") else {
        return;
    };
    let mut name = vec![0; len as usize];
    if memory.read(&caller, ptr as usize, &mut name).is_err() {
        return;
    }
    let name = String::from_utf8_lossy(&name).into_owned();
    let state = caller.data_mut();
    if enter == 1 {
        state.open.push((name, fuel, Instant::now()));
    } else if let Some(k) = state.open.iter().rposition(|(n, ..)| *n == name) {
        let (_, start, entered) = state.open.remove(k);
        let wall = entered.elapsed();
        // Fuel counts down.
        let used = start.saturating_sub(fuel);
        if state.open.is_empty() {
            state.spanned += used;
        }
        match state.spans.iter_mut().find(|s| s.name == name) {
            Some(span) => {
                span.fuel += used;
                span.wall += wall;
            }
            None => state.spans.push(Span {
                name,
                fuel: used,
                wall,
            }),
        }
    }
}

fn send_result_to_host(mut caller: Caller<'_, HostState>, ptr: u32, len: u32) {
    let Some(Extern::Memory(memory)) = caller.get_export("memory") else {
        caller.data_mut().fault = Some("no exported memory".into());
        return;
    };
    let mut output = vec![0; len as usize];
    if memory.read(&caller, ptr as usize, &mut output).is_err() {
        caller.data_mut().fault = Some(format!(
            "result of {len} bytes at {ptr:#x} is out of bounds"
        ));
        return;
    }
    caller.data_mut().output = output;
}

/// The engine of a measurement: `mode`'s translation, fuel metering on or
/// off (Typst's configuration).
fn engine(mode: wasmi::CompilationMode, metered: bool) -> Engine {
    let mut config = wasmi::Config::default();
    config.consume_fuel(metered);
    config.compilation_mode(mode);
    Engine::new(&config)
}

/// The interpreter's floor on this host: a loop of the cheapest
/// instructions there are (a load, an add, a xor, a store, a counter and a
/// branch; 10 fuel an iteration), run `iterations` times. Returns its fuel
/// (counted once on a metered engine) and its fastest wall time of `runs`
/// on an engine without metering, as Typst runs plugins. No plugin code
/// runs at fewer nanoseconds a unit of fuel than this, so `fuel ×` its ns
/// a unit is the least time any call of that fuel can take here.
pub fn interpreter_floor(iterations: u32, runs: usize) -> Result<(u64, Duration)> {
    const SPIN: &str = r#"(module (memory 1)
      (func (export "spin") (param $n i32)
        (local $i i32) (local $a i32) (local $b i32)
        (loop $next
          (local.set $a (i32.add (local.get $a)
            (i32.load (i32.and (local.get $i) (i32.const 0xfffc)))))
          (local.set $b (i32.xor (local.get $b) (local.get $a)))
          (i32.store (i32.and (i32.mul (local.get $i) (i32.const 4)) (i32.const 0xfffc))
            (local.get $b))
          (local.set $i (i32.add (local.get $i) (i32.const 1)))
          (br_if $next (i32.lt_u (local.get $i) (local.get $n))))))"#;
    let n = i32::try_from(iterations)
        .map_err(|_| Error::new(format!("{iterations} iterations do not fit an i32")))?;
    let spin = |metered: bool| -> Result<(Store<()>, wasmi::TypedFunc<i32, ()>)> {
        let engine = engine(wasmi::CompilationMode::LazyTranslation, metered);
        let module = Module::new(&engine, SPIN)
            .map_err(|err| Error::new(format!("the floor loop does not compile: {err}")))?;
        let mut store = Store::new(&engine, ());
        if metered {
            store
                .set_fuel(FUEL_BUDGET)
                .map_err(|err| Error::new(format!("cannot set fuel: {err}")))?;
        }
        let instance = Linker::<()>::new(&engine)
            .instantiate_and_start(&mut store, &module)
            .map_err(|err| Error::new(format!("cannot instantiate the floor loop: {err}")))?;
        let func = instance
            .get_typed_func::<i32, ()>(&store, "spin")
            .map_err(|err| Error::new(format!("the floor loop has no spin: {err}")))?;
        // One iteration first: wasmi translates the loop on its first call
        // (and charges that call for it).
        func.call(&mut store, 1)
            .map_err(|err| Error::new(format!("the floor loop trapped: {err}")))?;
        Ok((store, func))
    };
    let (mut store, func) = spin(true)?;
    store
        .set_fuel(FUEL_BUDGET)
        .map_err(|err| Error::new(format!("cannot set fuel: {err}")))?;
    func.call(&mut store, n)
        .map_err(|err| Error::new(format!("the floor loop trapped: {err}")))?;
    let fuel = FUEL_BUDGET - store.get_fuel().unwrap_or(0);

    let (mut store, func) = spin(false)?;
    let mut best = Duration::MAX;
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        func.call(&mut store, n)
            .map_err(|err| Error::new(format!("the floor loop trapped: {err}")))?;
        best = best.min(start.elapsed());
    }
    Ok((fuel, best))
}

/// The `(module, name)` of every import of a wasm module, in order.
pub fn imports(wasm: &[u8]) -> Result<Vec<(String, String)>> {
    let engine = Engine::default();
    let module = Module::new(&engine, wasm)
        .map_err(|err| Error::new(format!("not a valid wasm module: {err}")))?;
    Ok(module
        .imports()
        .map(|import| (import.module().to_string(), import.name().to_string()))
        .collect())
}
