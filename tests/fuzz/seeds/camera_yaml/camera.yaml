%YAML:1.0
# Camera of a doe dataset, in ORB-SLAM3's RGB-D settings format.
File.version: "1.0"
Camera.type: "PinHole"
Camera1.fx: 535.4
Camera1.fy: 539.2
Camera1.cx: 320.1
Camera1.cy: 247.6
Camera1.k1: 0
Camera1.k2: 0
Camera1.p1: 0
Camera1.p2: 0
Camera1.k3: 0
Camera.width: 640
Camera.height: 480
Camera.fps: 30
Camera.RGB: 1
RGBD.DepthMapFactor: 5000
