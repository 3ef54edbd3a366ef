#!/usr/bin/python3
"""TF.js graph model (model.json + .bin shards) -> ONNX opset 11, cut before post-processing.

Needs only Debian's python3-onnx and python3-numpy. The graph is walked back from the chosen output
tensors to the Placeholder and rebuilt in NCHW (weights transposed by construction):

  * input:  "input", float32 NHWC [N, H, W, 3] (N dynamic unless --batch), one Transpose to NCHW;
  * outputs: the chosen tensors, NCHW [N, C, h, w] (planar, like JointHeatmaps / ClassLogits);
  * _FusedConv2D / Conv2D / (Fused)DepthwiseConv2dNative -> Conv (group = C for depthwise) with TF
    "SAME" turned into explicit asymmetric pads (needs the shape tracker below);
  * Relu6 -> Relu(x) - Relu(x - 6), so that OpenCV 4.6 (which rejects opset-11 Clip with min/max
    inputs) and ONNX Runtime load the same file;
  * Mean over H, W (keep_dims) -> GlobalAveragePool; ResizeBilinear -> Resize (scales; half_pixel /
    align_corners / asymmetric as the TF attributes say); ConcatV2 on channels -> Concat axis 1;
  * batch-1 plumbing (Unpack / ExpandDims / Squeeze on axis 0, float Cast, Identity) -> identity: the
    sequences in these graphs compose to identity, which keeps the batch dimension free.

Recipe: docs/reference/peers.md §2. Example:
  tfjs_to_onnx.py movenet-lightning.json movenet.onnx --outputs StatefulPartitionedCall/Sigmoid:heat ...
"""
import argparse
import base64
import json
import math
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

IDENTITY_OPS = {"Identity", "Cast", "Unpack", "ExpandDims", "Squeeze", "Pack"}


def load_weights(model, model_dir):
    """Weights by name as float32/int32 numpy arrays (dequantising float16 / uint8 / uint16)."""
    weights = {}
    for group in model["weightsManifest"]:
        blob = b"".join(open(os.path.join(model_dir, p), "rb").read() for p in group["paths"])
        offset = 0
        for w in group["weights"]:
            shape = [int(s) for s in w["shape"]]
            count = int(np.prod(shape)) if shape else 1
            q = w.get("quantization")
            if q:
                qdt = {"float16": np.float16, "uint8": np.uint8, "uint16": np.uint16}[q["dtype"]]
                raw = np.frombuffer(blob, dtype=qdt, count=count, offset=offset)
                offset += raw.nbytes
                if q["dtype"] == "float16":
                    arr = raw.astype(np.float32)
                else:
                    arr = raw.astype(np.float32) * q["scale"] + q["min"]
            else:
                dt = {"float32": np.float32, "int32": np.int32, "bool": np.bool_}[w["dtype"]]
                arr = np.frombuffer(blob, dtype=dt, count=count, offset=offset)
                offset += arr.nbytes
            if w["dtype"] == "int32":
                arr = arr.astype(np.int32)
            weights[w["name"]] = arr.reshape(shape)
    return weights


def attr_s(node, key, default=None):
    a = node.get("attr", {}).get(key)
    return base64.b64decode(a["s"]).decode() if a and "s" in a else default


def attr_list_i(node, key):
    a = node.get("attr", {}).get(key)
    return [int(v) for v in a["list"].get("i", [])] if a and "list" in a else []


def attr_list_s(node, key):
    a = node.get("attr", {}).get(key)
    return [base64.b64decode(v).decode() for v in a["list"].get("s", [])] if a and "list" in a else []


def attr_b(node, key, default=False):
    a = node.get("attr", {}).get(key)
    return bool(a.get("b", False)) if a else default


def same_pads(size, k, s, d):
    out = math.ceil(size / s)
    total = max((out - 1) * s + (k - 1) * d + 1 - size, 0)
    return total // 2, total - total // 2


class Converter:
    def __init__(self, model, weights, input_hw, batch, relu6="relu"):
        self.relu6 = relu6
        self.nodes = {n["name"]: n for n in model["modelTopology"]["node"]}
        self.weights = weights
        self.input_hw = input_hw
        self.batch = batch
        self.onnx_nodes = []
        self.initializers = []
        self.names = {}  # tf tensor -> onnx tensor name
        self.shape = {}  # onnx tensor -> (C, H, W)
        self.counter = 0

    def fresh(self, base):
        self.counter += 1
        return f"{base.replace('/', '_')}__{self.counter}"

    def const(self, array, base):
        name = self.fresh(base)
        self.initializers.append(numpy_helper.from_array(np.ascontiguousarray(array), name))
        return name

    def emit(self, op, inputs, base, **attrs):
        out = self.fresh(base)
        self.onnx_nodes.append(helper.make_node(op, inputs, [out], **attrs))
        return out

    def weight(self, name):
        name = name.split(":")[0]
        if name not in self.weights:
            raise KeyError(f"constant {name} not found in the weights manifest")
        return self.weights[name]

    def is_const(self, name):
        return self.nodes.get(name.split(":")[0], {}).get("op") == "Const"

    def tensor(self, tf_name):
        """ONNX name of a TF tensor, converting its producer on first use."""
        key = tf_name.lstrip("^")
        if key.endswith(":0"):
            key = key[:-2]
        if key in self.names:
            return self.names[key]
        node = self.nodes[key.split(":")[0]]
        out = self.convert(node)
        self.names[key] = out
        return out

    def activation_const(self, arr, base):
        """A constant operand of an element-wise op on an NCHW activation (TF broadcast is NHWC)."""
        arr = np.asarray(arr, dtype=np.float32)
        if arr.ndim == 4:
            arr = arr.transpose(0, 3, 1, 2)
        elif arr.ndim == 1 and arr.size > 1:
            arr = arr.reshape(-1, 1, 1)
        elif arr.ndim == 3:
            arr = arr.transpose(2, 0, 1)
        return self.const(arr, base)

    def conv(self, node, depthwise):
        x = self.tensor(node["input"][0])
        c, h, w = self.shape[x]
        k = self.weight(node["input"][1]).astype(np.float32)
        kh, kw = k.shape[0], k.shape[1]
        if depthwise:  # HWCM -> (C*M) x 1 x kh x kw
            cin, mult = k.shape[2], k.shape[3]
            k = k.transpose(2, 3, 0, 1).reshape(cin * mult, 1, kh, kw)
            group, cout = cin, cin * mult
        else:  # HWIO -> OIHW
            k = k.transpose(3, 2, 0, 1)
            group, cout = 1, k.shape[0]
        strides = attr_list_i(node, "strides")[1:3] or [1, 1]
        dil = attr_list_i(node, "dilations")[1:3] or [1, 1]
        padding = attr_s(node, "padding", "VALID")
        if padding == "SAME":
            pt, pb = same_pads(h, kh, strides[0], dil[0])
            pl, pr = same_pads(w, kw, strides[1], dil[1])
        elif padding == "VALID":
            pt = pb = pl = pr = 0
        else:
            raise NotImplementedError(f"{node['name']}: padding {padding}")
        inputs = [x, self.const(k, node["name"] + "_W")]
        fused = attr_list_s(node, "fused_ops")
        if fused and fused[0] == "BiasAdd":
            inputs.append(self.const(self.weight(node["input"][2]).astype(np.float32).reshape(-1), node["name"] + "_B"))
            fused = fused[1:]
        elif fused:
            raise NotImplementedError(f"{node['name']}: fused ops {fused}")
        y = self.emit("Conv", inputs, node["name"], kernel_shape=[kh, kw], strides=strides, dilations=dil,
                      pads=[pt, pl, pb, pr], group=group)
        ho = (h + pt + pb - dil[0] * (kh - 1) - 1) // strides[0] + 1
        wo = (w + pl + pr - dil[1] * (kw - 1) - 1) // strides[1] + 1
        self.shape[y] = (cout, ho, wo)
        for op in fused:
            y = self.unary(op, y, node["name"])
        return y

    def unary(self, op, x, base):
        s = self.shape[x]
        if op == "Relu":
            y = self.emit("Relu", [x], base)
        elif op == "Relu6" and self.relu6 == "clip":  # one Clip: ORT fuses it into the Conv
            lo = self.const(np.array(0, np.float32), base + "_zero")
            hi = self.const(np.array(6, np.float32), base + "_six")
            y = self.emit("Clip", [x, lo, hi], base)
        elif op == "Relu6":  # Relu(x) - Relu(x - 6): portable to OpenCV 4.6 and ORT
            r = self.emit("Relu", [x], base + "_r6a")
            shifted = self.emit("Sub", [x, self.const(np.array(6, np.float32), base + "_six")], base + "_r6s")
            r2 = self.emit("Relu", [shifted], base + "_r6b")
            y = self.emit("Sub", [r, r2], base)
        elif op == "Sigmoid":
            y = self.emit("Sigmoid", [x], base)
        else:
            raise NotImplementedError(f"{base}: activation {op}")
        self.shape[y] = s
        return y

    def binary(self, node, onnx_op):
        a_name, b_name = node["input"][0], node["input"][1]
        ins, shapes = [], []
        for n in (a_name, b_name):
            if self.is_const(n):
                arr = self.weight(n)
                ins.append(self.activation_const(arr, node["name"]))
                shapes.append(None)
            else:
                t = self.tensor(n)
                ins.append(t)
                shapes.append(self.shape[t])
        y = self.emit(onnx_op, ins, node["name"])
        # The result has the larger operand's shape (squeeze-excite 1x1xC * HxWxC).
        known = [s for s in shapes if s is not None]
        self.shape[y] = max(known, key=lambda s: s[1] * s[2])
        return y

    def convert(self, node):
        op, name = node["op"], node["name"]
        if op == "Placeholder":
            h, w = self.input_hw
            t = self.emit("Transpose", ["input"], "input_nchw", perm=[0, 3, 1, 2])
            self.shape[t] = (3, h, w)
            return t
        if op in IDENTITY_OPS:
            if op == "Cast" and node.get("attr", {}).get("DstT", {}).get("type", "DT_FLOAT") != "DT_FLOAT":
                raise NotImplementedError(f"{name}: non-float Cast in the network body")
            if op in ("ExpandDims", "Unpack", "Squeeze", "Pack"):
                axis = None
                if op == "ExpandDims":
                    axis = int(self.weight(node["input"][1]).reshape(-1)[0])
                elif op == "Squeeze":
                    axis = (attr_list_i(node, "squeeze_dims") or [0])[0]
                else:
                    axis = int(node.get("attr", {}).get("axis", {}).get("i", 0))
                    if op == "Pack" and len([i for i in node["input"] if not i.startswith("^")]) != 1:
                        raise NotImplementedError(f"{name}: Pack of several tensors")
                if axis != 0:
                    raise NotImplementedError(f"{name}: {op} on axis {axis} (only batch plumbing is identity)")
            return self.tensor(node["input"][0])
        if op in ("_FusedConv2D", "Conv2D"):
            return self.conv(node, depthwise=False)
        if op in ("FusedDepthwiseConv2dNative", "DepthwiseConv2dNative"):
            return self.conv(node, depthwise=True)
        if op in ("Relu", "Relu6", "Sigmoid"):
            return self.unary(op, self.tensor(node["input"][0]), name)
        if op in ("Add", "AddV2"):
            return self.binary(node, "Add")
        if op == "Sub":
            return self.binary(node, "Sub")
        if op == "Mul":
            return self.binary(node, "Mul")
        if op == "RealDiv":
            return self.binary(node, "Div")
        if op == "Mean":
            axes = sorted(int(v) for v in self.weight(node["input"][1]).reshape(-1))
            if axes != [1, 2] or not attr_b(node, "keep_dims"):
                raise NotImplementedError(f"{name}: Mean over {axes}")
            x = self.tensor(node["input"][0])
            y = self.emit("GlobalAveragePool", [x], name)
            self.shape[y] = (self.shape[x][0], 1, 1)
            return y
        if op == "ConcatV2":
            ins = [i for i in node["input"] if not i.startswith("^")]
            axis = int(self.weight(ins[-1]).reshape(-1)[0])
            if axis not in (3, -1):
                raise NotImplementedError(f"{name}: ConcatV2 on axis {axis}")
            xs = [self.tensor(i) for i in ins[:-1]]
            y = self.emit("Concat", xs, name, axis=1)
            c = sum(self.shape[x][0] for x in xs)
            self.shape[y] = (c,) + self.shape[xs[0]][1:]
            return y
        if op == "ResizeBilinear":
            x = self.tensor(node["input"][0])
            c, h, w = self.shape[x]
            oh, ow = (int(v) for v in self.weight(node["input"][1]).reshape(-1))
            mode = ("align_corners" if attr_b(node, "align_corners") else
                    "half_pixel" if attr_b(node, "half_pixel_centers") else "asymmetric")
            roi = self.const(np.array([], np.float32), name + "_roi")
            scales = self.const(np.array([1, 1, oh / h, ow / w], np.float32), name + "_scales")
            y = self.emit("Resize", [x, roi, scales], name, mode="linear", coordinate_transformation_mode=mode)
            self.shape[y] = (c, oh, ow)
            return y
        raise NotImplementedError(f"{name}: op {op} is not supported (cut the graph before it)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model_json")
    ap.add_argument("output_onnx")
    ap.add_argument("--outputs", required=True,
                    help="comma-separated TF tensor[:onnx_name] to cut at, e.g. tower_0/keypoints:heat,tower_0/wh:wh")
    ap.add_argument("--input-size", type=int, nargs=2, metavar=("H", "W"),
                    help="input height and width (default: the Placeholder's static shape)")
    ap.add_argument("--batch", default="dynamic", help="'dynamic' (symbolic N) or a fixed batch size")
    ap.add_argument("--relu6", choices=("relu", "clip"), default="relu",
                    help="Relu6 as Relu(x) - Relu(x - 6) (default; OpenCV 4.6 reads it) or as one opset-11 Clip "
                         "(ONNX Runtime fuses it into the Conv; OpenCV 4.6 rejects it)")
    args = ap.parse_args()

    model = json.load(open(args.model_json))
    weights = load_weights(model, os.path.dirname(os.path.abspath(args.model_json)))
    placeholder = next(n for n in model["modelTopology"]["node"] if n["op"] == "Placeholder")
    if args.input_size:
        hw = tuple(args.input_size)
    else:
        dims = [int(d.get("size", -1)) for d in placeholder["attr"]["shape"]["shape"]["dim"]]
        hw = (dims[1], dims[2])
        if min(hw) <= 0:
            sys.exit(f"{args.model_json}: input size not static, pass --input-size H W")
    conv = Converter(model, weights, hw, args.batch, args.relu6)
    outputs = []
    for spec in args.outputs.split(","):
        tf_name, _, onnx_name = spec.partition(":")
        onnx_name = onnx_name or tf_name.replace("/", "_")
        t = conv.tensor(tf_name)
        conv.onnx_nodes.append(helper.make_node("Identity", [t], [onnx_name]))
        c, h, w = conv.shape[t]
        outputs.append((onnx_name, c, h, w))
    n = "N" if args.batch == "dynamic" else int(args.batch)
    graph = helper.make_graph(
        conv.onnx_nodes, os.path.splitext(os.path.basename(args.model_json))[0],
        [helper.make_tensor_value_info("input", TensorProto.FLOAT, [n, hw[0], hw[1], 3])],
        [helper.make_tensor_value_info(o, TensorProto.FLOAT, [n, c, h, w]) for o, c, h, w in outputs],
        conv.initializers)
    m = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)], producer_name="edgescene tfjs_to_onnx")
    m.ir_version = 6
    onnx.checker.check_model(m)
    tmp = args.output_onnx + ".tmp"
    onnx.save(m, tmp)
    os.replace(tmp, args.output_onnx)
    print(f"{args.output_onnx}: {len(conv.onnx_nodes)} nodes, input [{n},{hw[0]},{hw[1]},3], outputs "
          + ", ".join(f"{o}[{n},{c},{h},{w}]" for o, c, h, w in outputs), file=sys.stderr)


if __name__ == "__main__":
    main()
