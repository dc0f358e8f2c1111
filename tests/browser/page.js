// Runs in Chromium: compiles every module of the dump (getCompilationInfo: errors, warnings and
// their notes) and creates every compute pipeline with its override constants and the engine's
// bind group layout (override-dependent errors and workgroup limits only show there). The
// result is window.checkReport, then document.body.dataset.status = "pass" | "fail".

const report = {
  status: "running",
  adapter: "",
  log: [],
  modulesChecked: 0,
  pipelinesChecked: 0,
  pipelinesTotal: 0,
  problems: 0,
};
window.checkReport = report;

function log(line) {
  report.log.push(line);
  document.getElementById("log").textContent += line + "\n";
}

function problem(line) {
  report.problems++;
  log(`FAIL ${line}`);
}

// Runs `f` inside validation, internal and out-of-memory error scopes; returns its value and
// every error raised or thrown.
async function scoped(device, f) {
  for (const filter of ["validation", "internal", "out-of-memory"]) device.pushErrorScope(filter);
  let value;
  const errors = [];
  try {
    value = await f();
  } catch (e) {
    errors.push(e.message || String(e));
  }
  for (let i = 0; i < 3; i++) {
    const e = await device.popErrorScope();
    if (e) errors.push(e.message);
  }
  return { value, errors };
}

async function text(path) {
  const r = await fetch(path);
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}`);
  return r.text();
}

async function openDevice(pipelines) {
  if (!navigator.gpu) throw new Error("navigator.gpu is missing: WebGPU is not enabled in this browser");
  const adapter = await navigator.gpu.requestAdapter();
  if (!adapter) throw new Error("no WebGPU adapter (SwiftShader's Vulkan is expected)");
  const i = adapter.info || {};
  report.adapter = [i.vendor, i.architecture, i.device, i.description].filter(Boolean).join(", ");
  // The device gets the largest value each pipeline needs; an adapter that offers less fails
  // here, by name, instead of as a pipeline error.
  const requiredLimits = {};
  for (const p of pipelines) {
    for (const [k, v] of Object.entries(p.needs)) requiredLimits[k] = Math.max(requiredLimits[k] || 0, v);
  }
  for (const [k, v] of Object.entries(requiredLimits)) {
    if (adapter.limits[k] < v) {
      problem(`the adapter offers ${k} = ${adapter.limits[k]}, a pipeline needs ${v}`);
      requiredLimits[k] = adapter.limits[k];
    }
  }
  log(`device limits requested: ${JSON.stringify(requiredLimits)}`);
  // The features any pipeline needs (subgroup reductions need "subgroups"); one the adapter
  // lacks fails here, by name.
  const requiredFeatures = [...new Set(pipelines.flatMap((p) => p.features || []))];
  for (const f of requiredFeatures) {
    if (!adapter.features.has(f)) problem(`the adapter lacks the feature ${f}, which a pipeline needs`);
  }
  log(`device features requested: ${JSON.stringify(requiredFeatures)}`);
  const device = await adapter.requestDevice({
    requiredLimits,
    requiredFeatures: requiredFeatures.filter((f) => adapter.features.has(f)),
  });
  device.lost.then((l) => {
    if (report.status === "running") problem(`device lost: ${l.reason} ${l.message}`);
  });
  device.onuncapturederror = (e) => problem(`uncaptured error: ${e.error.message}`);
  return device;
}

async function compileModule(device, m) {
  const code = await text(`/dump/${m.file}`);
  const { value, errors } = await scoped(device, async () => {
    const module = device.createShaderModule({ label: m.name, code });
    return { module, info: await module.getCompilationInfo() };
  });
  if (!value) {
    errors.forEach((e) => problem(`${m.file}: ${e}`));
    return null;
  }
  // A compile error is also raised in the validation scope, as one text; it is reported once,
  // from the compilation info, with its line and position.
  const compileErrors = value.info.messages.some((msg) => msg.type === "error");
  if (!compileErrors) errors.forEach((e) => problem(`${m.file}: ${e}`));
  let bad = errors.length > 0;
  for (const msg of value.info.messages) {
    const at = `${m.file}:${msg.lineNum}:${msg.linePos}`;
    if (msg.type === "info") {
      log(`     ${at}: note: ${msg.message}`);
    } else {
      bad = true;
      problem(`${at}: ${msg.type}: ${msg.message}`);
    }
  }
  report.modulesChecked++;
  log(`${bad ? "bad " : "ok  "} module ${m.file} (${code.length} bytes, ${value.info.messages.length} messages)`);
  return bad ? null : value.module;
}

function bindGroupLayout(device, bindings) {
  return device.createBindGroupLayout({
    entries: bindings.map((b) => ({
      binding: b.binding,
      visibility: GPUShaderStage.COMPUTE,
      buffer: { type: b.type, hasDynamicOffset: !!b.hasDynamicOffset, minBindingSize: b.minBindingSize || 0 },
    })),
  });
}

// The layout's errors are raised in error scopes, pushed and popped in one synchronous step (so
// pipelines compiling side by side never share a scope); the pipeline's own errors (override
// values, workgroup limits, compilation) reject its promise with a GPUPipelineError.
async function createPipeline(device, module, p) {
  const t0 = performance.now();
  const filters = ["validation", "internal", "out-of-memory"];
  filters.forEach((f) => device.pushErrorScope(f));
  const errors = [];
  let pending = null;
  try {
    const layout = device.createPipelineLayout({ bindGroupLayouts: [bindGroupLayout(device, p.bindings)] });
    pending = device.createComputePipelineAsync({
      label: p.name,
      layout,
      compute: { module, entryPoint: p.entryPoint, constants: p.constants },
    });
  } catch (e) {
    errors.push(e.message || String(e));
  }
  const scopes = filters.map(() => device.popErrorScope());
  if (pending) {
    try {
      await pending;
    } catch (e) {
      errors.push(e.message || String(e));
    }
  }
  for (const e of await Promise.all(scopes)) if (e) errors.push(e.message);
  report.pipelinesChecked++;
  const ms = Math.round(performance.now() - t0);
  if (errors.length) errors.forEach((e) => problem(`pipeline ${p.name}: ${e}`));
  else log(`ok   pipeline ${p.name} (${ms} ms)`);
}

// Runs `tasks` (functions returning promises), at most `width` at a time.
async function inParallel(tasks, width) {
  let next = 0;
  const worker = async () => {
    while (next < tasks.length) await tasks[next++]();
  };
  await Promise.all(Array.from({ length: Math.min(width, tasks.length) }, worker));
}

async function run() {
  const dump = JSON.parse(await text("/dump/pipelines.json"));
  report.pipelinesTotal = dump.pipelines.length;
  if (dump.modules.length === 0 || dump.pipelines.length === 0) throw new Error("the dump holds no modules or no pipelines");
  const covered = dump.coveredBy || [];
  if (covered.length) {
    log(`${covered.length} more pipelines differ from a checked one only in loop and array sizes (WG, SMEM_VEC4S): not compiled again`);
  }
  const device = await openDevice(dump.pipelines);
  const modules = {};
  for (const m of dump.modules) modules[m.name] = await compileModule(device, m);
  // Dawn creates async pipelines on worker threads: as many at once as the machine has cores.
  const width = Math.max(1, Math.min(navigator.hardwareConcurrency || 1, 8));
  log(`creating up to ${width} pipelines at a time`);
  const tasks = dump.pipelines.map((p) => async () => {
    if (modules[p.module]) await createPipeline(device, modules[p.module], p);
    else log(`skip pipeline ${p.name}: its module did not compile`);
  });
  await inParallel(tasks, width);
}

run()
  .catch((e) => problem(e.message || String(e)))
  .finally(() => {
    report.status = report.problems === 0 && report.pipelinesChecked === report.pipelinesTotal ? "pass" : "fail";
    document.body.dataset.status = report.status;
  });
