"""Minimal read-only view of a TFLite flatbuffer (tensorflow/lite/schema/schema.fbs).

Only the tables and fields the SSD converter needs. Field numbers follow schema.fbs: field i
of a table lives at vtable offset 4 + 2 * i.
"""

import flatbuffers
import flatbuffers.flexbuffers
import numpy as np
from flatbuffers import number_types as N

# TensorType -> numpy dtype (schema.fbs enum TensorType).
TENSOR_DTYPES = {0: np.float32, 1: np.float16, 2: np.int32, 3: np.uint8, 4: np.int64,
                 7: np.int16, 9: np.int8}

# BuiltinOperator codes used by SSD MobileNet graphs.
BUILTIN_NAMES = {0: "ADD", 2: "CONCATENATION", 3: "CONV_2D", 4: "DEPTHWISE_CONV_2D",
                 6: "DEQUANTIZE", 14: "LOGISTIC", 22: "RESHAPE", 32: "CUSTOM", 114: "QUANTIZE"}

# ActivationFunctionType.
ACTIVATIONS = {0: "NONE", 1: "RELU", 2: "RELU_N1_TO_1", 3: "RELU6", 4: "TANH"}


class _Table:
    """A flatbuffer table with readers addressed by schema field number."""

    def __init__(self, buf, pos):
        self._t = flatbuffers.table.Table(buf, pos)

    def _off(self, field):
        return self._t.Offset(4 + 2 * field)

    def _scalar(self, field, flags, default):
        o = self._off(field)
        return self._t.Get(flags, o + self._t.Pos) if o else default

    def _string(self, field):
        o = self._off(field)
        return self._t.String(o + self._t.Pos).decode() if o else ""

    def _vector(self, field, flags):
        o = self._off(field)
        return self._t.GetVectorAsNumpy(flags, o) if o else np.zeros(0, N.to_numpy_type(flags))

    def _tables(self, field, cls):
        o = self._off(field)
        if not o:
            return []
        start = self._t.Vector(o)
        return [cls(self._t.Bytes, self._t.Indirect(start + 4 * i))
                for i in range(self._t.VectorLen(o))]

    def _table(self, field, cls):
        o = self._off(field)
        return cls(self._t.Bytes, self._t.Indirect(o + self._t.Pos)) if o else None


class Options(_Table):
    """Any builtin options table; callers read fields by number (see schema.fbs)."""

    def int(self, field, default=0):
        return self._scalar(field, N.Int32Flags, default)

    def byte(self, field, default=0):
        return self._scalar(field, N.Int8Flags, default)

    def ints(self, field):
        return self._vector(field, N.Int32Flags)


class Quantization(_Table):
    def min(self): return self._vector(0, N.Float32Flags)
    def max(self): return self._vector(1, N.Float32Flags)
    def scale(self): return self._vector(2, N.Float32Flags)
    def zero_point(self): return self._vector(3, N.Int64Flags)
    def quantized_dimension(self): return self._scalar(6, N.Int32Flags, 0)


class Tensor(_Table):
    def shape(self): return [int(d) for d in self._vector(0, N.Int32Flags)]
    def type(self): return self._scalar(1, N.Int8Flags, 0)
    def buffer(self): return self._scalar(2, N.Uint32Flags, 0)
    def name(self): return self._string(3)
    def quantization(self): return self._table(4, Quantization)


class Operator(_Table):
    def opcode_index(self): return self._scalar(0, N.Uint32Flags, 0)
    def inputs(self): return [int(i) for i in self._vector(1, N.Int32Flags)]
    def outputs(self): return [int(i) for i in self._vector(2, N.Int32Flags)]
    def options(self): return self._table(4, Options)

    def custom_options(self):
        data = self._vector(5, N.Uint8Flags)
        return flatbuffers.flexbuffers.Loads(bytes(data)) if len(data) else {}


class SubGraph(_Table):
    def tensors(self): return self._tables(0, Tensor)
    def inputs(self): return [int(i) for i in self._vector(1, N.Int32Flags)]
    def outputs(self): return [int(i) for i in self._vector(2, N.Int32Flags)]
    def operators(self): return self._tables(3, Operator)


class OperatorCode(_Table):
    def custom_code(self): return self._string(1)

    def builtin_code(self):
        # Newer writers fill the int32 field 3; older ones only the int8 field 0.
        return max(self._scalar(0, N.Int8Flags, 0), self._scalar(3, N.Int32Flags, 0))


class Buffer(_Table):
    def data(self): return self._vector(0, N.Uint8Flags)


class Model(_Table):
    def operator_codes(self): return self._tables(1, OperatorCode)
    def subgraphs(self): return self._tables(2, SubGraph)
    def buffers(self): return self._tables(4, Buffer)


def load_model(path):
    with open(path, "rb") as f:
        buf = bytearray(f.read())
    root = flatbuffers.encode.Get(N.UOffsetTFlags.packer_type, buf, 0)
    return Model(buf, root)


def tensor_data(model_buffers, tensor):
    """The constant contents of `tensor` as a numpy array of its shape, or None."""
    data = model_buffers[tensor.buffer()].data()
    if len(data) == 0:
        return None
    return np.frombuffer(data.tobytes(), TENSOR_DTYPES[tensor.type()]).reshape(tensor.shape())
