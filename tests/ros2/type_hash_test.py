#!/usr/bin/env python3
"""ROS 2 type hashes (tools/ros2_msgs.py, RIHS01) against hashes ROS 2 itself gives."""
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import ros2_msgs  # noqa: E402


class TypeHash(unittest.TestCase):
    def test_builtin_time_has_ros2s_hash(self):
        # builtin_interfaces/msg/Time, as every ROS 2 from Iron on announces it (rosidl's own
        # generator's output, published in ROS 2's generated type support).
        self.assertEqual(ros2_msgs.type_hash("Time", "int32 sec\nuint32 nanosec\n", "Time.msg", "builtin_interfaces"),
                         "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197")

    def test_a_comment_or_a_field_order_counts_as_rosidl_says(self):
        base = ros2_msgs.type_hash("M", "float64 x  # m\nfloat64[] v\n", "M.msg")
        self.assertEqual(base, ros2_msgs.type_hash("M", "# a header\nfloat64 x\nfloat64[] v  # values\n", "M.msg"))
        self.assertNotEqual(base, ros2_msgs.type_hash("M", "float64[] v\nfloat64 x\n", "M.msg"))
        self.assertNotEqual(base, ros2_msgs.type_hash("M", "float64 x\nfloat64[4] v\n", "M.msg"))

    def test_an_unknown_type_is_refused_with_its_line(self):
        with self.assertRaisesRegex(ros2_msgs.IdlError, r"M.msg:2: .*'geometry_msgs/Pose p'"):
            ros2_msgs.type_hash("M", "float64 x\ngeometry_msgs/Pose p\n", "M.msg")


if __name__ == "__main__":
    unittest.main()
