// Golden tensors for the converter test: runs the original TF.js graph model with the pure-JS CPU
// backend (@tensorflow/tfjs-core + tfjs-converter + tfjs-backend-cpu, pinned by scripts/fetch_models)
// on a fixed input and writes the chosen intermediate tensors as raw little-endian float32 (NHWC).
//
//   node tfjs_golden.js MODEL.json OUT_DIR int32|float32 tf_tensor:name[,tf_tensor:name...]
//
// OUT_DIR/golden.json lists {input: {shape, file}, outputs: {name: {shape, file}}}.
const fs = require('fs');
const path = require('path');
const tf = require('@tensorflow/tfjs-core');
require('@tensorflow/tfjs-backend-cpu');
const tfconv = require('@tensorflow/tfjs-converter');

/// The fixed test input: a deterministic 0..255 pattern (smooth gradients + a hashed texture), the
/// same formula as tests/sensor/converter_golden_test.cpp documents.
function fixedInput(h, w) {
  const data = new Float32Array(h * w * 3);
  for (let y = 0; y < h; ++y)
    for (let x = 0; x < w; ++x)
      for (let c = 0; c < 3; ++c) {
        const smooth = (x * 255) / w * (c === 0) + (y * 255) / h * (c === 1) + ((x + y) * 127) / (w + h) * (c === 2);
        const hash = ((x * 73856093) ^ (y * 19349663) ^ (c * 83492791)) >>> 0;
        data[(y * w + x) * 3 + c] = Math.floor(0.7 * smooth + 0.3 * (hash % 256));
      }
  return data;
}

async function main() {
  const [modelJson, outDir, dtype, specs] = process.argv.slice(2);
  if (!specs) throw new Error('usage: node tfjs_golden.js MODEL.json OUT_DIR int32|float32 tensor:name,...');
  await tf.setBackend('cpu');
  const model = JSON.parse(fs.readFileSync(modelJson, 'utf8'));
  const dir = path.dirname(modelJson);
  const specsW = model.weightsManifest.flatMap((g) => g.weights);
  const bin = Buffer.concat(model.weightsManifest.flatMap((g) => g.paths.map((p) => fs.readFileSync(path.join(dir, p)))));
  const weightData = bin.buffer.slice(bin.byteOffset, bin.byteOffset + bin.byteLength);
  const graph = await tfconv.loadGraphModel(tf.io.fromMemory({ modelTopology: model.modelTopology, weightSpecs: specsW, weightData,
                                                                format: model.format, generatedBy: model.generatedBy,
                                                                convertedBy: model.convertedBy, signature: model.signature }));
  const shape = graph.inputs[0].shape.map((d) => (d === -1 || d === null ? 1 : d));
  const input = fixedInput(shape[1], shape[2]);
  const x = tf.tensor(dtype === 'int32' ? Int32Array.from(input) : input, shape, dtype);
  const pairs = specs.split(',').map((s) => s.split(':'));
  const outs = await graph.executeAsync(x, pairs.map((p) => p[0]));
  fs.mkdirSync(outDir, { recursive: true });
  const meta = { model: path.basename(modelJson), tfjs: tf.version_core, input: { shape, file: 'input.f32' }, outputs: {} };
  fs.writeFileSync(path.join(outDir, 'input.f32'), Buffer.from(input.buffer));
  (Array.isArray(outs) ? outs : [outs]).forEach((t, i) => {
    const name = pairs[i][1];
    const data = Float32Array.from(t.dataSync());
    fs.writeFileSync(path.join(outDir, name + '.f32'), Buffer.from(data.buffer));
    meta.outputs[name] = { shape: t.shape, file: name + '.f32' };
  });
  fs.writeFileSync(path.join(outDir, 'golden.json'), JSON.stringify(meta, null, 1));
  console.error(`${outDir}: ${Object.keys(meta.outputs).join(', ')} from ${meta.model} (tfjs ${tf.version_core})`);
}

main().catch((e) => { console.error(e.message || e); process.exit(1); });
