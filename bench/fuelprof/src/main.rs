//! fuelprof: where the plugin's wasmi fuel goes, region by region.
//!
//!     fuelprof PLUGIN.wasm MODEL OPTIONS_JSON [TOP]
//!
//! Renders MODEL twice on one instance of PLUGIN (a build with a name
//! section: `wasm-opt -g`) and profiles the second render, the render of a
//! cached model (`FUELPROF_FIRST=1`: the first call instead). A *region* is
//! what one wasmi `ConsumeFuel` instruction charges: wasmi 0.51 starts one
//! at a function's entry, a loop's header and each arm of an `if`; a wasm
//! `block` starts none, so everything up to the next region boundary is
//! charged on entry, taken or not. Prints fuel per function and the TOP
//! regions (total, entries, fuel per entry, function, instruction offset);
//! `FUELPROF_DUMP=FILE` writes the wasmi instructions of those regions
//! (`FUELPROF_ALL=1`: past the region's end too, to see what follows).
//! Then the regions charged most for instructions that did not run (the
//! patch records which `ConsumeFuel` pays for each instruction and counts
//! each dispatch); `FUELPROF_PAID=FILE` lists the instructions each of
//! them pays for, with how often each ran.
//! `FUELPROF_OPS=KIND`: the instructions dispatched by kind and where those
//! of KIND ran (fuel is one an instruction, host time is not: see the
//! block). `FUELPROF_TRANSLATED=1`: the functions the call translated,
//! largest first (what a first call's lazy translation is charged for).
//! Built against wasmi patched by `wasmi-profile.patch` (see
//! `bench/fuelprof.sh`); a development tool, not part of Maquette.
use std::collections::HashMap;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 4 {
        eprintln!("usage: fuelprof PLUGIN.wasm MODEL OPTIONS_JSON [TOP]");
        std::process::exit(2);
    }
    let wasm = std::fs::read(&a[1]).expect("the plugin");
    let model = std::fs::read(&a[2]).expect("the model");
    let options = a[3].clone();
    let top: usize = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(40);
    let format = a[2].rsplit('.').next().unwrap_or("").to_ascii_lowercase();
    let names = function_names(&wasm);

    wasmi::profile::start();
    let mut plugin = maquette::wasm_runner::WasmPlugin::load(&wasm).expect("a plugin");
    let args: [&[u8]; 4] = [format.as_bytes(), &model, options.as_bytes(), b"bytes"];
    let first_only = std::env::var("FUELPROF_FIRST").is_ok();
    if !first_only {
        let first = plugin.call("render", &args).expect("a call");
        first.into_result().expect("a render");
        wasmi::profile::reset_hits();
    }
    let call = plugin.call("render", &args).expect("a call");
    let fuel = call.fuel;
    call.into_result().expect("a render");
    let Some(prof) = wasmi::profile::take() else {
        return;
    };

    let mut funcs = prof.funcs.clone();
    funcs.sort_by_key(|f| f.1);
    // (function index, instruction offset) of an instruction address.
    let locate = |ip: usize| -> Option<(u32, usize, usize)> {
        let i = funcs.partition_point(|f| f.1 <= ip);
        let f = *funcs.get(i.checked_sub(1)?)?;
        let size = std::mem::size_of::<wasmi_ir::Instruction>();
        (ip < f.1 + f.2).then(|| (f.0, (ip - f.1) / size, f.1 + f.2))
    };
    let name = |f: u32, n: usize| -> String {
        names
            .get(&f)
            .map_or("?".into(), |s| s.chars().take(n).collect())
    };
    if std::env::var("FUELPROF_TRANSLATED").is_ok() {
        // What the call translated (wasmi translates a function on its first
        // call and charges 7 fuel a byte of its body), largest first.
        let sizes = body_sizes(&wasm);
        let mut translated: Vec<(usize, u32)> = prof
            .funcs
            .iter()
            .map(|f| (sizes.get(&f.0).copied().unwrap_or(0), f.0))
            .collect();
        translated.sort_by(|a, b| b.cmp(a));
        let bytes: usize = translated.iter().map(|t| t.0).sum();
        println!(
            "translated {} functions, {bytes} bytes of bodies",
            translated.len()
        );
        for (size, f) in translated.iter().take(top) {
            println!("{size:8} {f:5} {}", name(*f, 100));
        }
    }
    let mut per_func: HashMap<u32, u64> = HashMap::new();
    // (total, entries, fuel per entry, function, offset, address)
    let mut regions: Vec<(u64, u64, u64, u32, usize, usize)> = Vec::new();
    // (fuel charged but not dispatched, entries, fuel per entry,
    // dispatched per entry, function, offset)
    let mut idle: Vec<(i64, u64, u64, f64, u32, usize)> = Vec::new();
    let mut total = 0;
    // Each dispatched instruction to the region that pays for it.
    let maps = wasmi::profile::FUEL_MAPS
        .lock()
        .unwrap()
        .take()
        .unwrap_or_default();
    let mut ran: HashMap<usize, u64> = HashMap::new();
    let dispatched = wasmi::profile::take_dispatched();
    for (&ip, &n) in &dispatched {
        let Some((func, off, _)) = locate(ip) else {
            continue;
        };
        let Some(&payer) = maps.get(&func).and_then(|m| m.get(off)) else {
            continue;
        };
        if payer != u32::MAX {
            let size = std::mem::size_of::<wasmi_ir::Instruction>();
            *ran.entry(ip - (off - payer as usize) * size).or_default() += n;
        }
    }
    for (&ip, &(count, f, _)) in &prof.hits {
        total += count * f;
        let (func, off, _) = locate(ip).unwrap_or((u32::MAX, 0, 0));
        *per_func.entry(func).or_default() += count * f;
        regions.push((count * f, count, f, func, off, ip));
        let ran = ran.get(&ip).copied().unwrap_or(0);
        idle.push((
            (count * f) as i64 - ran as i64,
            count,
            f,
            ran as f64 / count as f64,
            func,
            off,
        ));
    }
    let which = if first_only {
        "first call"
    } else {
        "render of the cached model"
    };
    println!("call fuel {fuel} ({which}); in regions {total}; the rest is lazy translation (7 fuel a byte of each function first called)");
    let mut per_func: Vec<_> = per_func.into_iter().collect();
    per_func.sort_by(|a, b| b.1.cmp(&a.1));
    println!("\n== per function, Mfuel");
    for (f, fuel) in per_func.iter().take(25) {
        println!("{:8.3}  {:5} {}", *fuel as f64 / 1e6, f, name(*f, 110));
    }
    regions.sort_by(|a, b| b.0.cmp(&a.0));
    println!("\n== regions: Mfuel, entries x fuel per entry, function, instruction offset");
    let line = |r: &(u64, u64, u64, u32, usize, usize), width: usize| {
        let (fuel, entries, each, func, offset) = (r.0 as f64 / 1e6, r.1, r.2, r.3, r.4);
        format!(
            "{fuel:8.3} M {entries:9} x {each:6}  {func:5} @{offset:6} {}",
            name(func, width)
        )
    };
    for r in regions.iter().take(top) {
        println!("{}", line(r, 70));
    }
    // wasmi charges a block's fuel on entry for all its straight-line
    // code, nested `block`s included, whether a branch skips them or not:
    // code a hot region is charged for and seldom runs (a rare path, a
    // panic call) shows here. Calls blur it: a callee's instructions after
    // its last `ConsumeFuel` and the caller's after the return count to the
    // callee's region.
    idle.sort_by(|a, b| b.0.cmp(&a.0));
    println!("\n== charged, not run: Mfuel, entries x fuel per entry (run per entry), function, instruction offset");
    for r in idle.iter().take(top.min(25)) {
        println!(
            "{:8.3} M {:9} x {:6} ({:6.1})  {:5} @{:6} {}",
            r.0 as f64 / 1e6,
            r.1,
            r.2,
            r.3,
            r.4,
            r.5,
            name(r.4, 60)
        );
    }
    // `FUELPROF_PAID=FILE`: the instructions each of those regions pays
    // for, wherever they lie, with how often each ran.
    if let Ok(path) = std::env::var("FUELPROF_PAID") {
        let size = std::mem::size_of::<wasmi_ir::Instruction>();
        let mut out = String::new();
        for r in idle.iter().take(top.min(25)) {
            let (Some(map), Some(f)) = (maps.get(&r.4), funcs.iter().find(|f| f.0 == r.4)) else {
                continue;
            };
            out += &format!(
                "\n==== {:.3} M not run: {} x {} (run {:.1}) @{} {}\n",
                r.0 as f64 / 1e6,
                r.1,
                r.2,
                r.3,
                r.5,
                name(r.4, 200)
            );
            for (k, &payer) in map.iter().enumerate() {
                if payer as usize != r.5 {
                    continue;
                }
                let ip = f.1 + k * size;
                // SAFETY: as in the dump below: inside a live compiled function.
                #[allow(unsafe_code)]
                let text = format!("{:?}", unsafe { &*(ip as *const wasmi_ir::Instruction) });
                let n = dispatched.get(&ip).copied().unwrap_or(0);
                out += &format!(
                    "  {n:9} @{k:6} {}\n",
                    text.chars().take(150).collect::<String>()
                );
            }
        }
        std::fs::write(&path, out).expect("the paid listing");
    }
    if let Ok(op) = std::env::var("FUELPROF_OPS") {
        // Fuel is one a wasmi instruction, time is not: an `I8x16Shuffle`
        // costs wasmi about 150 host instructions (a byte loop), an
        // `F32x4Mul` about 6 (callgrind). The instructions dispatched by
        // kind, and where the kind `op` (e.g. I8x16Shuffle) ran.
        let mut kinds: HashMap<String, u64> = HashMap::new();
        let mut at: HashMap<u32, u64> = HashMap::new();
        for (&ip, &n) in &dispatched {
            // SAFETY: as in the dump below: inside a live compiled function.
            #[allow(unsafe_code)]
            let text = format!("{:?}", unsafe { &*(ip as *const wasmi_ir::Instruction) });
            let kind: String = text.chars().take_while(|c| c.is_alphanumeric()).collect();
            if kind == op {
                *at.entry(locate(ip).map_or(u32::MAX, |l| l.0)).or_default() += n;
            }
            *kinds.entry(kind).or_default() += n;
        }
        let mut kinds: Vec<_> = kinds.into_iter().collect();
        kinds.sort_by(|a, b| b.1.cmp(&a.1));
        println!("\n== dispatched by kind");
        for (k, n) in kinds.iter().take(top) {
            println!("{n:10} {k}");
        }
        let mut at: Vec<_> = at.into_iter().collect();
        at.sort_by(|a, b| b.1.cmp(&a.1));
        println!("\n== {op} by function");
        for (f, n) in at.iter().take(top) {
            println!("{n:10} {f:5} {}", name(*f, 100));
        }
    }
    if let Ok(path) = std::env::var("FUELPROF_DUMP") {
        let all = std::env::var("FUELPROF_ALL").is_ok();
        let mut out = String::new();
        for r in regions.iter().take(top) {
            let Some((_, _, end)) = locate(r.5) else {
                continue;
            };
            out += &format!("\n==== {}\n", line(r, 200));
            let mut p = r.5 as *const wasmi_ir::Instruction;
            for k in 0..(r.2 as usize * 3 + 40).min(1500) {
                if p as usize >= end {
                    break;
                }
                // SAFETY: `p` lies inside a compiled function of the live
                // plugin (bounded by `end`); wasmi's code is never freed
                // while the engine lives.
                #[allow(unsafe_code)]
                let text = format!("{:?}", unsafe { &*p });
                if k > 0 && text.starts_with("ConsumeFuel") {
                    out += "  -- next region\n";
                    if !all {
                        break;
                    }
                }
                out += &format!("  {text}\n");
                #[allow(unsafe_code)]
                {
                    p = unsafe { p.add(1) };
                }
            }
        }
        std::fs::write(&path, out).expect("the dump");
    }
    // The engine's code is read above; leave it to the process's end.
    std::mem::forget(plugin);
}

/// Function names from the plugin's name section.
fn function_names(wasm: &[u8]) -> HashMap<u32, String> {
    let mut names = HashMap::new();
    for payload in wasmparser::Parser::new(0).parse_all(wasm).flatten() {
        if let wasmparser::Payload::CustomSection(c) = payload {
            if let wasmparser::KnownCustom::Name(reader) = c.as_known() {
                for n in reader.into_iter().flatten() {
                    if let wasmparser::Name::Function(map) = n {
                        for f in map.into_iter().flatten() {
                            names.insert(f.index, f.name.to_string());
                        }
                    }
                }
            }
        }
    }
    names
}

fn body_sizes(wasm: &[u8]) -> HashMap<u32, usize> {
    let mut out = HashMap::new();
    let mut idx = 0u32;
    for p in wasmparser::Parser::new(0).parse_all(wasm).flatten() {
        match p {
            wasmparser::Payload::ImportSection(r) => {
                for i in r.into_iter().flatten() {
                    if matches!(i.ty, wasmparser::TypeRef::Func(_)) {
                        idx += 1;
                    }
                }
            }
            wasmparser::Payload::CodeSectionEntry(b) => {
                out.insert(idx, b.range().len());
                idx += 1;
            }
            _ => {}
        }
    }
    out
}
