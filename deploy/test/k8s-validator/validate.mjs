// Validates the Kubernetes manifests of a kustomization directory (deploy/k8s) without a
// cluster, in three layers, and exits 1 naming every problem:
//   1. schema: each object is checked by kubernetes-models' validators, which are compiled
//      from the Kubernetes 1.27 OpenAPI schema (types, required fields, enums, int32 and
//      quantity formats) -- the API server's own schema, not a copy written by hand;
//   2. strict fields: the same objects are type-checked by TypeScript against kubernetes-models'
//      interfaces (generated from the same schema); an object literal's excess-property check
//      rejects any unknown or misspelt field at any depth, as `kubectl --validate=strict` would;
//   3. consistency, what no schema can say: selectors match the pod labels, Service target
//      ports are named container ports, probes use a container port, worker threads follow the
//      CPU request, the worker drain (preStop + --grace) fits in terminationGracePeriodSeconds
//      and outlasts the coordinator's --resolve-interval, and a PodDisruptionBudget covers the
//      workers. Everything is listed in kustomization.yaml.
// usage: node validate.mjs DIR     (run by deploy/test/k8s-validate.sh)
import fs from "node:fs";
import path from "node:path";
import { execFileSync } from "node:child_process";
import { fileURLToPath } from "node:url";
import YAML from "yaml";

const here = path.dirname(fileURLToPath(import.meta.url));
const dir = process.argv[2];
if (!dir) { console.error("usage: node validate.mjs DIR"); process.exit(2); }
const problems = [];
const problem = (where, text) => problems.push(`${where}: ${text}`);

// --- load: every resource of the kustomization, every document of each file
const kustomization = YAML.parse(fs.readFileSync(path.join(dir, "kustomization.yaml"), "utf8"));
const listed = kustomization.resources || [];
for (const f of fs.readdirSync(dir)) {
  if (f.endsWith(".yaml") && f !== "kustomization.yaml" && !listed.includes(f)) {
    problem(f, "not listed in kustomization.yaml resources");
  }
}
const objects = [];
for (const file of listed) {
  const docs = YAML.parseAllDocuments(fs.readFileSync(path.join(dir, file), "utf8"));
  docs.forEach((doc, i) => {
    if (doc.errors.length) { problem(`${file}#${i}`, doc.errors.map(e => e.message).join("; ")); return; }
    const o = doc.toJS();
    if (o) objects.push({ where: `${file}#${i} ${o.kind}/${o.metadata?.name}`, o });
  });
}

// --- 1. schema
const modulePath = (o) => `kubernetes-models/${o.apiVersion}/${o.kind}`;
for (const { where, o } of objects) {
  let Model;
  try {
    Model = (await import(modulePath(o)))[o.kind];
  } catch {
    problem(where, `unknown apiVersion/kind ${o.apiVersion} ${o.kind}`);
    continue;
  }
  try {
    new Model(o).validate();
  } catch (e) {
    const details = (e.errors || []).map(x => `${x.instancePath || "/"} ${x.message}`).join("; ");
    problem(where, `schema: ${details || e.message}`);
  }
}

// --- 2. strict fields (TypeScript excess-property checks on the objects as literals)
{
  const lines = [];
  objects.forEach(({ o }, i) => {
    lines.push(`import type { I${o.kind} as T${i} } from "${modulePath(o)}";`);
  });
  // One object per line, after the imports: tsc's line number names the object.
  objects.forEach(({ o }, i) => {
    lines.push(`export const o${i}: T${i} = ${JSON.stringify(o)};`);
  });
  const tmp = fs.mkdtempSync(path.join(here, ".check-"));
  const ts = path.join(tmp, "manifests.ts");
  fs.writeFileSync(ts, lines.join("\n") + "\n");
  try {
    execFileSync(process.execPath, [path.join(here, "node_modules/typescript/bin/tsc"), "--noEmit",
      "--strict", "--skipLibCheck", "--module", "nodenext", "--moduleResolution", "nodenext",
      "--target", "es2022", ts], { cwd: here, encoding: "utf8" });
  } catch (e) {
    const text = ((e.stdout || "") + (e.stderr || "")).trim().split("\n");
    let named = 0;
    for (const t of text) {
      const m = t.match(/manifests\.ts\((\d+),\d+\): (.*)/);
      const index = m ? Number(m[1]) - 1 - objects.length : -1;
      if (index < 0 || index >= objects.length) continue;
      problem(objects[index].where, `strict: ${m[2]}`);
      ++named;
    }
    if (named === 0) problem("tsc", text.join(" | "));
  } finally {
    fs.rmSync(tmp, { recursive: true, force: true });
  }
}

// --- 3. consistency
const byKind = (k) => objects.filter(({ o }) => o.kind === k);
const matches = (selector, labels) =>
  Object.entries(selector || {}).every(([k, v]) => labels?.[k] === v);
const flag = (args, name) => {  // value of --name=V or --name V in a command line
  for (let i = 0; i < args.length; i++) {
    if (args[i].startsWith(`${name}=`)) return args[i].slice(name.length + 1);
    if (args[i] === name) return args[i + 1];
  }
  return undefined;
};
const pods = byKind("Deployment").map(({ where, o }) => ({ where, o, spec: o.spec?.template?.spec, labels: o.spec?.template?.metadata?.labels }));
for (const d of pods) {
  if (!matches(d.o.spec?.selector?.matchLabels, d.labels)) problem(d.where, "selector does not match the pod template labels");
  for (const c of d.spec?.containers || []) {
    const ports = new Set((c.ports || []).flatMap(p => [p.name, p.containerPort]));
    for (const probe of ["readinessProbe", "livenessProbe"]) {
      const port = c[probe]?.grpc?.port;
      if (c[probe] && !ports.has(port)) problem(d.where, `${probe} port ${port} is not a container port`);
    }
  }
}
for (const { where, o } of byKind("Service")) {
  const target = pods.filter(d => matches(o.spec?.selector, d.labels));
  if (target.length === 0) { problem(where, "selects no Deployment's pods"); continue; }
  for (const p of o.spec.ports || []) {
    const named = target.every(d => d.spec.containers.some(c => (c.ports || []).some(cp => cp.name === p.targetPort || cp.containerPort === p.targetPort)));
    if (!named) problem(where, `targetPort ${p.targetPort} is not a port of the selected pods`);
  }
}
const worker = pods.find(d => d.spec?.containers?.[0]?.command?.[0] === "tolgrasp-worker");
const coordinator = pods.find(d => d.spec?.containers?.[0]?.command?.[0] === "tolgrasp-coordinator");
if (!worker) problem("deploy/k8s", "no Deployment runs tolgrasp-worker");
if (!coordinator) problem("deploy/k8s", "no Deployment runs tolgrasp-coordinator");
if (worker && coordinator) {
  const c = worker.spec.containers[0];
  const cpu = String(c.resources?.requests?.cpu ?? "");
  const cpuLimit = String(c.resources?.limits?.cpu ?? cpu);
  let threads = flag(c.command, "--threads");
  const ref = /^\$\((\w+)\)$/.exec(threads || "");
  if (ref) {  // --threads=$(VAR): VAR must be the container's own requests.cpu in whole CPUs
    const env = (c.env || []).find(e => e.name === ref[1]);
    const field = env?.valueFrom?.resourceFieldRef;
    if (!(field && field.resource === "requests.cpu" && String(field.divisor ?? "1") === "1" && (field.containerName ?? c.name) === c.name)) {
      problem(worker.where, `--threads=$(${ref[1]}) is not the container's requests.cpu`);
    }
    threads = cpu;
  }
  if (!/^[1-9]\d*$/.test(cpu)) problem(worker.where, `CPU request ${cpu} is not a whole number of CPUs (threads are whole)`);
  if (threads !== cpu) problem(worker.where, `--threads ${threads} differs from the CPU request ${cpu}`);
  if (cpuLimit !== cpu) problem(worker.where, `CPU limit ${cpuLimit} differs from the request ${cpu}: threads would be throttled or idle`);
  const grace = Number(flag(c.command, "--grace") ?? 2);  // the worker's default
  const pre = c.lifecycle?.preStop?.exec?.command;
  const preStop = pre && pre[0] === "sleep" ? Number(pre[1]) : 0;
  const period = worker.spec.terminationGracePeriodSeconds ?? 30;
  const resolve = Number(flag(coordinator.spec.containers[0].command, "--resolve-interval") ?? 5);
  if (!(preStop > resolve)) problem(worker.where, `preStop sleep ${preStop} s must outlast the coordinator's --resolve-interval ${resolve} s`);
  if (!(period >= preStop + grace + 1)) problem(worker.where, `terminationGracePeriodSeconds ${period} < preStop ${preStop} + --grace ${grace} + 1`);
  if (!(worker.spec.topologySpreadConstraints || []).some(t => t.topologyKey === "kubernetes.io/hostname" && matches(t.labelSelector?.matchLabels, worker.labels))) {
    problem(worker.where, "no topology spread of the workers over nodes");
  }
  const pdb = byKind("PodDisruptionBudget").find(({ o }) => matches(o.spec?.selector?.matchLabels, worker.labels));
  if (!pdb) problem(worker.where, "no PodDisruptionBudget selects the workers");
  const workers = flag(coordinator.spec.containers[0].command, "--workers") || "";
  const svc = byKind("Service").find(({ o }) => o.spec?.clusterIP === "None" && matches(o.spec?.selector, worker.labels));
  if (!svc) problem(worker.where, "no headless Service selects the workers");
  else if (!workers.startsWith(`dns:///${svc.o.metadata.name}.`)) problem(coordinator.where, `--workers ${workers} does not name the headless Service ${svc.o.metadata.name}`);
}

for (const { where } of objects) if (!problems.some(p => p.startsWith(where))) console.log(`ok ${where}`);
for (const p of problems) console.error(`k8s-validate: ${p}`);
console.log(`${objects.length} objects, ${problems.length} problems`);
process.exit(problems.length ? 1 : 0);
