"""The simulator's device outputs, one topic per sensing device, named once for the simulator
that publishes them and the driver components that relay them (docs/node-stack.md). The
camera's image is reduced to marker candidates and the lux at the lens; the kinect's depth to
its scan row."""

from __future__ import annotations

DEVICE_TOPICS: dict[str, str] = {
    "lidar": "device/lidar/scan",
    "kinect": "device/kinect/depth",
    "camera": "device/camera/image",
}
