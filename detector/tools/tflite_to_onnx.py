#!/usr/bin/python3
"""Converts a uint8-quantized TFLite SSD (MobileNet V2 family) into a float ONNX graph.

The ONNX graph stops before TFLite_Detection_PostProcess: it outputs the raw box encodings
`boxes` [B, N, 4] (ty, tx, th, tw per anchor) and the sigmoid class scores `scores`
[B, N, C + 1] (column 0 background) for a batch of B images. Feature maps are NCHW; the
input `image` is [B, 3, H, W] RGB scaled to [-1, 1]. The post-processing op's anchors (y, x,
h, w normalised) are written as CSV beside the model so that the C++ anchor generator can be
checked against them.

With --lean the graph is rewritten where OpenCV 4.6's CPU kernels are slow, computing the same
outputs (to float rounding): a stride-1 depthwise convolution narrower than OpenCV's vectorized
depthwise kernel accepts is widened with zero columns on the right and cut back.

With --int8 SIDE (an experiment, docs/experiments.md "Detector speed"; the outputs change) the
dense convolutions whose input is at most SIDE x SIDE run in int8 between QuantizeLinear and
DequantizeLinear at TFLite's own activation scales.

Usage: tflite_to_onnx.py MODEL.tflite OUT.onnx [--anchors OUT.csv] [--lean]
                         [--int8 SIDE [--int8-no-heads]]
"""

import argparse
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

import tflite_schema as tfl

# Opset 10: OpenCV 4.6 reads Clip bounds only as attributes (opset 11 made them inputs).
OPSET = 10

# OpenCV 4.6 runs a depthwise convolution whose output is narrower than this through its generic
# kernel, about 5x slower per pixel (measured: 960 channels 10x10 1.0 ms, 10x18 0.2 ms).
OPENCV_DEPTHWISE_MIN_WIDTH = 18


def dequantize(tensor, data):
    """Float values of a quantized constant (per-tensor or per-axis scale and zero point)."""
    q = tensor.quantization()
    if tensor.type() == 0 or q is None or len(q.scale()) == 0:
        return data.astype(np.float32)
    scale, zero = q.scale().astype(np.float32), q.zero_point().astype(np.float32)
    if len(scale) > 1:  # per-axis: broadcast along the quantized dimension
        shape = [1] * data.ndim
        shape[q.quantized_dimension()] = -1
        scale, zero = scale.reshape(shape), zero.reshape(shape)
    return ((data.astype(np.float32) - zero) * scale).astype(np.float32)


def quantized_range(tensor):
    """The real interval a quantized activation can represent: the implied fused activation."""
    q = tensor.quantization()
    lo, hi = {3: (0, 255), 9: (-128, 127)}[tensor.type()]
    s, z = float(q.scale()[0]), float(q.zero_point()[0])
    return s * (lo - z), s * (hi - z)


def same_pads(in_hw, kernel_hw, stride_hw, dilation_hw):
    """TensorFlow SAME padding as explicit ONNX pads [top, left, bottom, right]."""
    begin, end = [], []
    for size, k, s, d in zip(in_hw, kernel_hw, stride_hw, dilation_hw):
        out = -(-size // s)
        total = max((out - 1) * s + (k - 1) * d + 1 - size, 0)
        begin.append(total // 2)
        end.append(total - total // 2)
    return begin + end


class Converter:
    def __init__(self, model, lean=False, int8_side=0, int8_heads=True):
        self.model = model
        self.lean = lean
        self.int8_side = int8_side
        self.int8_heads = int8_heads
        self.q = {}              # TFLite tensor index -> ONNX name of its int8 value
        self.quant_names = set()  # activations whose scale and zero point are constants already
        self.graph = model.subgraphs()[0]
        self.tensors = self.graph.tensors()
        self.buffers = model.buffers()
        self.codes = model.operator_codes()
        self.nodes, self.initializers = [], []
        self.names = {}    # TFLite tensor index -> ONNX value name
        self.nchw = set()  # TFLite tensor indices held as NCHW in ONNX
        self.outputs = []
        self.anchors = None

    # --- helpers -------------------------------------------------------------------------
    def constant(self, name, array):
        self.initializers.append(numpy_helper.from_array(np.ascontiguousarray(array), name))
        return name

    def node(self, op, inputs, output, **attrs):
        self.nodes.append(helper.make_node(op, inputs, [output], name=output, **attrs))
        return output

    def weights(self, index):
        t = self.tensors[index]
        return dequantize(t, tfl.tensor_data(self.buffers, t))

    def clip_to_range(self, value, index):
        lo, hi = quantized_range(self.tensors[index])
        name = self.tensors[index].name()
        return self.node("Clip", [value], name + "/clip", min=lo, max=hi)

    def activation_scale(self, index):
        """TFLite's scale and zero point of activation `index`, the zero point as int8."""
        q = self.tensors[index].quantization()
        return float(q.scale()[0]), int(q.zero_point()[0]) - 128

    def quant_params(self, index):
        """ONNX names of the scale and zero point of activation `index`."""
        s, z = self.activation_scale(index)
        name = self.tensors[index].name()
        # OpenCV 4.6 finds an int8 value's scale and zero point by name: X_quantized has X_scale
        # and X_zero_point.
        if index not in self.quant_names:
            self.quant_names.add(index)
            self.constant(name + "_scale", np.array(s, np.float32))
            self.constant(name + "_zero_point", np.array(z, np.int8))
        return [name + "_scale", name + "_zero_point"]

    def value(self, index):
        """ONNX name of tensor `index` as float (dequantized if it was computed in int8)."""
        return self.converted(index, self.names, self.q, "DequantizeLinear", "/dequantize")

    def qvalue(self, index):
        """ONNX name of tensor `index` as int8 (quantized with TFLite's scale if float)."""
        return self.converted(index, self.q, self.names, "QuantizeLinear", "_quantized")

    def converted(self, index, wanted, held, op, suffix):
        """Tensor `index` in the `wanted` names, converted by `op` from the `held` ones once."""
        if index not in wanted:
            wanted[index] = self.node(op, [held[index]] + self.quant_params(index),
                                      self.tensors[index].name() + suffix)
        return wanted[index]

    def as_nhwc(self, index):
        """ONNX name of tensor `index` laid out as TFLite holds it."""
        name = self.value(index)
        if index in self.nchw:
            return self.node("Transpose", [name], name + "/nhwc", perm=[0, 2, 3, 1])
        return name

    # --- operators -----------------------------------------------------------------------
    def conv(self, op, depthwise):
        x, w, b = op.inputs()
        (y,) = op.outputs()
        opt = op.options()
        if depthwise:  # [1, kh, kw, C*m] -> [C*m, 1, kh, kw]
            weight = self.weights(w).transpose(3, 0, 1, 2)
            fields = dict(stride_w=1, stride_h=2, dil_w=5, dil_h=6)
        else:  # OHWI -> OIHW
            weight = self.weights(w).transpose(0, 3, 1, 2)
            fields = dict(stride_w=1, stride_h=2, dil_w=4, dil_h=5)
        stride = [opt.int(fields["stride_h"], 1), opt.int(fields["stride_w"], 1)]
        dilation = [opt.int(fields["dil_h"], 1), opt.int(fields["dil_w"], 1)]
        kernel = list(weight.shape[2:])
        in_hw = self.tensors[x].shape()[1:3]
        pads = same_pads(in_hw, kernel, stride, dilation) if opt.byte(0) == 0 else [0, 0, 0, 0]
        out_width = self.tensors[y].shape()[2]
        widen = (OPENCV_DEPTHWISE_MIN_WIDTH - out_width
                 if self.lean and depthwise and stride == [1, 1] else 0)
        if widen > 0:  # zero columns on the right: the real columns see the same padding
            pads = pads[:3] + [pads[3] + widen]  # OpenCV's Padding layer costs far less
        # OpenCV inserts a slow Padding layer before a conv with asymmetric explicit pads, but
        # its SAME mode pads the TensorFlow way (the extra row / column at the end) in the conv.
        same_upper = pads[:2] != pads[2:] and widen <= 0
        padding = {"auto_pad": "SAME_UPPER"} if same_upper else {"pads": pads}
        group = self.tensors[x].shape()[3] if depthwise else 1
        name = self.tensors[y].name()
        attrs = dict(kernel_shape=kernel, strides=stride, dilations=dilation, group=group,
                     **padding)
        if self.in_int8(in_hw, depthwise, name):
            self.qconv(x, y, b, weight, name, attrs)
            return
        inputs = [self.value(x), self.constant(name + "/W", weight),
                  self.constant(name + "/B", self.weights(b))]
        conv = self.node("Conv", inputs, name + "/conv", **attrs)
        self.names[y] = self.clip_to_range(conv, y)
        if widen > 0:
            self.names[y] = self.columns(self.names[y], out_width, name + "/narrow")
        self.nchw.add(y)

    def in_int8(self, in_hw, depthwise, name):
        """Whether a convolution runs in int8 (--int8): dense, its input at most SIDE x SIDE."""
        head = name.startswith("BoxPredictor")
        return (self.int8_side > 0 and max(in_hw) <= self.int8_side and not depthwise
                and (self.int8_heads or not head))

    def qconv(self, x, y, b, weight, name, attrs):
        """Convolution y = conv(x) in int8: TFLite's activation scales, the weights requantized
        symmetric per output channel (OpenCV 4.6 ignores a weight zero point); the saturation to
        y's int8 range is its fused activation."""
        w_max = np.abs(weight).reshape(weight.shape[0], -1).max(axis=1)
        w_scale = np.where(w_max > 0, w_max / 127, 1.0)
        wq = np.clip(np.round(weight / w_scale.reshape(-1, 1, 1, 1)), -127, 127).astype(np.int8)
        bias = np.round(self.weights(b) / (self.activation_scale(x)[0] * w_scale))
        inputs = ([self.qvalue(x)] + self.quant_params(x) +
                  [self.constant(name + "/Wq", wq),
                   self.constant(name + "/Ws", w_scale.astype(np.float32)),
                   self.constant(name + "/Wz", np.zeros(len(w_scale), np.int8))] +
                  self.quant_params(y) +
                  [self.constant(name + "/Bq", np.clip(bias, -2**31, 2**31 - 1).astype(np.int32))])
        self.q[y] = self.node("QLinearConv", inputs, name + "_quantized", **attrs)
        self.nchw.add(y)

    def columns(self, value, width, name):
        """The first `width` columns of an NCHW value."""
        bounds = [self.constant(name + suffix, np.array([v], np.int64))
                  for suffix, v in (("/starts", 0), ("/ends", width), ("/axes", 3))]
        return self.node("Slice", [value] + bounds, name)

    def add(self, op):
        a, b = op.inputs()
        (y,) = op.outputs()
        total = self.node("Add", [self.value(a), self.value(b)], self.tensors[y].name() + "/add")
        self.names[y] = self.clip_to_range(total, y)
        if a in self.nchw:
            self.nchw.add(y)

    def reshape(self, op):
        x = op.inputs()[0]
        (y,) = op.outputs()
        name = self.tensors[y].name()
        # -1: any batch (the TFLite graph's is 1), so that OpenCV can read several images at once
        shape = np.array([-1] + list(self.tensors[y].shape()[1:]), np.int64)
        shape = self.constant(name + "/shape", shape)
        self.names[y] = self.node("Reshape", [self.as_nhwc(x), shape], name + "/reshape")

    def concat(self, op):
        (y,) = op.outputs()
        inputs, axis = op.inputs(), op.options().int(0)
        if all(i in self.nchw for i in inputs):  # feature maps stay NCHW: remap the NHWC axis
            axis = [0, 2, 3, 1][axis % 4]
            names = [self.value(i) for i in inputs]
            self.nchw.add(y)
        else:
            names = [self.as_nhwc(i) for i in inputs]
        self.names[y] = self.node("Concat", names, self.tensors[y].name() + "/concat", axis=axis)

    def logistic(self, op):
        (x,), (y,) = op.inputs(), op.outputs()
        self.names[y] = self.node("Sigmoid", [self.value(x)], self.tensors[y].name() + "/sigmoid")
        if x in self.nchw:
            self.nchw.add(y)

    def postprocess(self, op):
        boxes, scores, anchors = op.inputs()
        self.outputs = [(self.node("Identity", [self.as_nhwc(boxes)], "boxes"), boxes),
                        (self.node("Identity", [self.as_nhwc(scores)], "scores"), scores)]
        self.anchors = self.weights(anchors)
        self.options = op.custom_options()

    def run(self):
        (inp,) = self.graph.inputs()
        _, h, w, c = self.tensors[inp].shape()
        self.names[inp] = "image"
        self.nchw.add(inp)
        for op in self.graph.operators():
            code = self.codes[op.opcode_index()]
            kind = tfl.BUILTIN_NAMES.get(code.builtin_code(), str(code.builtin_code()))
            if kind == "CONV_2D":
                self.conv(op, depthwise=False)
            elif kind == "DEPTHWISE_CONV_2D":
                self.conv(op, depthwise=True)
            elif kind == "ADD":
                self.add(op)
            elif kind == "RESHAPE":
                self.reshape(op)
            elif kind == "CONCATENATION":
                self.concat(op)
            elif kind == "LOGISTIC":
                self.logistic(op)
            elif kind == "CUSTOM" and code.custom_code() == "TFLite_Detection_PostProcess":
                self.postprocess(op)
            else:
                raise SystemExit(f"tflite_to_onnx: unsupported operator {kind} "
                                 f"{code.custom_code()}")
        if not self.outputs:
            raise SystemExit("tflite_to_onnx: no TFLite_Detection_PostProcess op: not an SSD")
        graph = helper.make_graph(
            self.nodes, "ssd", [helper.make_tensor_value_info("image", TensorProto.FLOAT,
                                                              ["N", c, h, w])],
            [helper.make_tensor_value_info(name, TensorProto.FLOAT,
                                           ["N"] + list(self.tensors[i].shape()[1:]))
             for name, i in self.outputs],
            self.initializers)
        model = helper.make_model(graph, producer_name="semvtr tflite_to_onnx",
                                  opset_imports=[helper.make_opsetid("", OPSET)])
        onnx.checker.check_model(model)
        return model


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tflite")
    parser.add_argument("onnx")
    parser.add_argument("--anchors", help="write the post-processing anchors (y,x,h,w) as CSV")
    parser.add_argument("--lean", action="store_true",
                        help="rewrite the graph where OpenCV's CPU kernels are slow (same outputs)")
    parser.add_argument("--int8", type=int, default=0, metavar="SIDE",
                        help="experiment (changes the outputs): run the dense convolutions whose "
                             "input is at most SIDE x SIDE in int8")
    parser.add_argument("--int8-no-heads", action="store_true",
                        help="with --int8: the box and class predictors stay float")
    args = parser.parse_args(argv)
    converter = Converter(tfl.load_model(args.tflite), lean=args.lean, int8_side=args.int8,
                          int8_heads=not args.int8_no_heads)
    model = converter.run()
    onnx.save(model, args.onnx)
    if args.anchors:
        np.savetxt(args.anchors, converter.anchors, fmt="%.6f", delimiter=",",
                   header="y_center,x_center,height,width (normalised)", comments="")
    o = converter.options
    print(f"tflite_to_onnx: wrote {args.onnx}: {len(converter.nodes)} nodes, "
          f"{len(converter.anchors)} anchors, scales y/x/h/w "
          f"{o.get('y_scale')}/{o.get('x_scale')}/{o.get('h_scale')}/{o.get('w_scale')}")


if __name__ == "__main__":
    main(sys.argv[1:])
