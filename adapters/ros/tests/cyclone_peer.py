#!/usr/bin/env python3
"""Cyclone DDS peer for the geosem node's interop test (run inside the test's
loopback-only network namespace; see cyclone_interop.rs).

Publishes sensor_msgs/Image under ROS 2 names (topic rt/camera/image_raw,
type sensor_msgs::msg::dds_::Image_, reliable, XCDR1 as rmw uses): first a bad
one (step too short) in every five, the rest good rgb8 frames; exits 0 once it
has received a geometry_msgs/Twist on rt/cmd_vel that moves (linear.x or
angular.z non-zero) and sent a bad frame after that.
"""
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, sequence, uint8, uint32
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class Image(IdlStruct, typename="sensor_msgs::msg::dds_::Image_"):
    header: Header
    height: uint32
    width: uint32
    encoding: str
    is_bigendian: uint8
    step: uint32
    data: sequence[uint8]


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Twist(IdlStruct, typename="geometry_msgs::msg::dds_::Twist_"):
    linear: Vector3
    angular: Vector3


def main() -> int:
    timeout_s = float(sys.argv[1]) if len(sys.argv) > 1 else 60.0
    qos = Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.History.KeepLast(10),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )
    dp = DomainParticipant(0)
    writer = DataWriter(dp, Topic(dp, "rt/camera/image_raw", Image), qos=qos)
    reader = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=qos)
    w, h = 64, 48
    pixels = list(bytes([90, 120, 200]) * (w * h))
    deadline = time.time() + timeout_s
    n = 0
    got = None
    while time.time() < deadline:
        now = time.time()
        stamp = Time(sec=int(now), nanosec=int((now % 1) * 1e9))
        step = w * 3 if n % 5 else w  # every fifth frame is bad: step too short
        writer.write(Image(Header(stamp, "camera"), h, w, "rgb8", 0, step, pixels))
        n += 1
        for t in reader.take(N=20):
            if got is None and (t.linear.x != 0.0 or t.angular.z != 0.0):
                got = (t.linear.x, t.angular.z, n)
        # Go on until a bad frame was sent after the node answered: frames
        # written before discovery completes reach no one.
        if got is not None and n >= got[2] + 6:
            print(f"cyclone peer: got Twist linear.x={got[0]} angular.z={got[1]} after {got[2]} images", flush=True)
            return 0
        time.sleep(0.05)
    print(f"cyclone peer: no moving Twist on rt/cmd_vel within {timeout_s} s ({n} images sent)", flush=True)
    return 1


if __name__ == "__main__":
    sys.exit(main())
