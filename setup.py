from glob import glob

from setuptools import find_packages, setup

PACKAGE = "cfontsm_ros"

# ROS 2 Jazzy from PyPI's wheels (CPython 3.11), for machines with no ROS install.
ROS = [
    "ros-jazzy-rclpy[fastrtps]",
    "ros-jazzy-sensor-msgs",
    "ros-jazzy-std-msgs",
    "ros-jazzy-std-srvs",
    "ros-jazzy-diagnostic-msgs",
    "ros-jazzy-trajectory-msgs",
    "ros-jazzy-builtin-interfaces",
    "ros-jazzy-rcl-interfaces",
]

setup(
    name=PACKAGE,
    version="0.1.0",
    description="TDE + CFONTSM control of a cable-driven 2-DoF arm, with a ROS-free core",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(exclude=["test", "bench"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/config/gains", glob("config/gains/*.yaml")),
        *((f"share/{PACKAGE}/config/gains/{d}", glob(f"config/gains/{d}/*.yaml")) for d in ("family", "500hz", "250hz")),
        (f"share/{PACKAGE}/config/scenarios", glob("config/scenarios/*")),
        (f"share/{PACKAGE}/config/families", glob("config/families/*.yaml")),
    ],
    install_requires=["numpy>=1.24", "scipy>=1.10", "PyYAML>=6", "matplotlib>=3.6",
                      "python-can>=4.3", "python-can-remote>=0.3", "canopen>=2.3", "rosbags>=0.10"],
    extras_require={
        "ros": ROS,
        "test": ["pytest>=7", "pytest-xdist>=3", "hypothesis>=6", "ruff>=0.6", "catkin_pkg", "colcon-core", "colcon-ros",
                 "colcon-python-setup-py"],
    },
    zip_safe=True,
    entry_points={"console_scripts": [
        "cfontsm = cfontsm_ros.tools.cli:main",
        "controller = cfontsm_ros.nodes.controller:main",
        "sim_plant = cfontsm_ros.nodes.sim_plant:main",
        "bridge = cfontsm_ros.nodes.bridge:main",
        "drive_emulator = cfontsm_ros.nodes.drive_emulator:main",
        "emulated_arm = cfontsm_ros.nodes.emulated_arm:main",
        "recorder = cfontsm_ros.nodes.recorder:main",
    ]},
)
