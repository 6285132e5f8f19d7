// The GLB reader of the walkthrough viewer (`twopass view`; loaded before
// viewer.js, which uses these as globals): the container, accessors and
// node transforms of glTF 2.0, as much as the baked scene uses.
'use strict';

const COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };
const TYPED = { 5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array, 5125: Uint32Array, 5126: Float32Array };
const NORMALIZE = { 5120: 127, 5121: 255, 5122: 32767, 5123: 65535 };

// Splits a GLB into its JSON and BIN chunks (glTF 2.0, section 4.4).
function parseGlb(buf) {
  const dv = new DataView(buf);
  if (buf.byteLength < 20 || dv.getUint32(0, true) !== 0x46546c67) throw new Error('scene.glb: not a GLB file');
  if (dv.getUint32(4, true) !== 2) throw new Error('scene.glb: not glTF 2.0');
  let json = null, bin = null;
  for (let off = 12; off + 8 <= buf.byteLength;) {
    const length = dv.getUint32(off, true), type = dv.getUint32(off + 4, true);
    if (off + 8 + length > buf.byteLength) throw new Error('scene.glb: a chunk runs past the end');
    const body = new Uint8Array(buf, off + 8, length);
    if (type === 0x4e4f534a) json = JSON.parse(new TextDecoder().decode(body));
    else if (type === 0x004e4942) bin = body;
    off += 8 + length;
  }
  if (!json) throw new Error('scene.glb: no JSON chunk');
  return { json, bin };
}

// An accessor's elements as a tightly packed typed array (floats for
// attributes, normalised integers scaled to [0, 1]); byteStride honoured.
function readAccessor(g, index, asFloat) {
  const acc = g.json.accessors[index];
  const n = COMPONENTS[acc.type], T = TYPED[acc.componentType];
  const out = asFloat ? new Float32Array(acc.count * n) : new T(acc.count * n);
  if (acc.bufferView === undefined) return out; // all zeros, per the spec
  const bv = g.json.bufferViews[acc.bufferView];
  if ((bv.buffer || 0) !== 0 || !g.bin) throw new Error('scene.glb: only the BIN chunk buffer is supported');
  const base = g.bin.byteOffset + (bv.byteOffset || 0) + (acc.byteOffset || 0);
  const stride = bv.byteStride || n * T.BYTES_PER_ELEMENT;
  const k = asFloat && acc.normalized ? 1 / NORMALIZE[acc.componentType] : 1;
  if (stride === n * T.BYTES_PER_ELEMENT && (T === Float32Array || !asFloat) && k === 1) {
    // Tightly packed (what twopass writes): one copy.
    out.set(new T(g.bin.buffer, base, acc.count * n));
    return out;
  }
  for (let i = 0; i < acc.count; i++) {
    const src = new T(g.bin.buffer, base + i * stride, n);
    for (let c = 0; c < n; c++) out[i * n + c] = asFloat ? src[c] * k : src[c];
  }
  return out;
}

// Unaligned data (a stride not a multiple of the type) would make the typed
// view above throw; copy the chunk so every view starts aligned.
function alignedGlb(g) {
  const copy = new Uint8Array(g.bin.byteLength);
  copy.set(g.bin);
  return { json: g.json, bin: copy };
}

// A node's local matrix (column-major), from `matrix` or T * R * S.
function localMatrix(node) {
  if (node.matrix) return node.matrix.slice();
  const [x, y, z, w] = node.rotation || [0, 0, 0, 1];
  const [sx, sy, sz] = node.scale || [1, 1, 1];
  const [tx, ty, tz] = node.translation || [0, 0, 0];
  return [
    (1 - 2 * (y * y + z * z)) * sx, 2 * (x * y + z * w) * sx, 2 * (x * z - y * w) * sx, 0,
    2 * (x * y - z * w) * sy, (1 - 2 * (x * x + z * z)) * sy, 2 * (y * z + x * w) * sy, 0,
    2 * (x * z + y * w) * sz, 2 * (y * z - x * w) * sz, (1 - 2 * (x * x + y * y)) * sz, 0,
    tx, ty, tz, 1,
  ];
}

function mul4(a, b) { // column-major a * b
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) for (let k = 0; k < 4; k++) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

