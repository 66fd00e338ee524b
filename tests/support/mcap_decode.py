#!/usr/bin/env python3
"""Decode an sdh2 MCAP export with two independent ROS 2 decoders and print what it holds.

    python3 mcap_decode.py FILE.mcap TICK_INDEX

Reads the file with the `mcap` reader and decodes every message with `mcap-ros2-support`
(its own CDR parser over the file's ros2msg schemas); decodes the same messages of the
chosen tick again with `rosbags` (types registered from the file's schemas) and checks both
agree. Prints one JSON object: profile, topics with their schema names and counts, the joint
names, the tick's joint positions, tactile matrices and pressures, the /tf child frames, the
step indices and contact distances, and the log times of the first and last messages.
"""
import json
import sys

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

path, tick_index = sys.argv[1], int(sys.argv[2])
out = {"topics": {}, "log_times": {}}
store = get_typestore(Stores.EMPTY)
registered = set()
per_topic = {}
with open(path, "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    out["profile"] = reader.get_header().profile
    for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
        t = out["topics"].setdefault(
            channel.topic,
            {"schema": schema.name, "encoding": schema.encoding,
             "message_encoding": channel.message_encoding, "count": 0},
        )
        t["count"] += 1
        out["log_times"].setdefault(channel.topic, []).append(message.log_time)
        if message.publish_time != message.log_time:
            raise SystemExit(f"{channel.topic}: publish time differs from log time")
        if schema.name not in registered:
            store.register(get_types_from_msg(schema.data.decode(), schema.name))
            registered.add(schema.name)
        idx = per_topic.get(channel.topic, 0)
        per_topic[channel.topic] = idx + 1
        if channel.topic == "/sdh_controller/joint_states":
            out.setdefault("joint_names", list(decoded.name))
            if list(decoded.name) != out["joint_names"]:
                raise SystemExit("joint names change between messages")
            stamp = decoded.header.stamp.sec * 1_000_000_000 + decoded.header.stamp.nanosec
            if stamp != message.log_time:
                raise SystemExit("a joint state's header stamp is not its log time")
        if channel.topic == "/sdh2/step":
            out.setdefault("steps", []).append(
                {"k": decoded.k, "qc": decoded.qc, "distance_mm": decoded.distance_mm})
        if idx != tick_index:
            continue
        # The second, independent decoder must read the same values.
        other = store.deserialize_cdr(message.data, schema.name)
        if channel.topic == "/sdh_controller/joint_states":
            out["positions"] = list(decoded.position)
            assert list(other.position) == out["positions"], "rosbags disagrees on positions"
            assert list(other.name) == out["joint_names"], "rosbags disagrees on names"
            out["velocity_len"] = len(decoded.velocity)
        elif channel.topic == "/sdh_controller/tactile_data":
            out["tactile"] = [
                {"matrix_id": m.matrix_id, "cells_x": m.cells_x, "cells_y": m.cells_y,
                 "tactile_array": list(m.tactile_array)}
                for m in decoded.tactile_matrix
            ]
            assert [list(m.tactile_array) for m in other.tactile_matrix] == \
                [m["tactile_array"] for m in out["tactile"]], "rosbags disagrees on tactile"
        elif channel.topic == "/sdh_controller/pressure":
            out["pressure"] = [
                {"sensor_name": p.sensor_name, "cells_x": p.cells_x, "cells_y": p.cells_y,
                 "pressure": list(p.pressure)}
                for p in decoded.pressure_list
            ]
            assert [p.sensor_name for p in other.pressure_list] == \
                [p["sensor_name"] for p in out["pressure"]], "rosbags disagrees on pressure"
        elif channel.topic == "/tf":
            out["tf_children"] = [tr.child_frame_id for tr in decoded.transforms]
            out["tf_parents"] = sorted({tr.header.frame_id for tr in decoded.transforms})
            q = [(tr.transform.rotation.x, tr.transform.rotation.y, tr.transform.rotation.z,
                  tr.transform.rotation.w) for tr in decoded.transforms]
            out["tf_quat_norms"] = [sum(c * c for c in v) for v in q]
            assert [tr.child_frame_id for tr in other.transforms] == out["tf_children"]
        elif channel.topic == "/sdh2/contacts":
            out["contacts"] = {"width": decoded.width,
                               "fields": [fl.name for fl in decoded.fields],
                               "bytes": len(decoded.data)}
            assert other.width == decoded.width
for topic, times in out["log_times"].items():
    if times != sorted(times):
        raise SystemExit(f"{topic}: log times go backwards")
    out["log_times"][topic] = [times[0], times[-1]]
print(json.dumps(out))
