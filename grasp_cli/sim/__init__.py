"""Checking planned grasps in a physics simulator (MuJoCo): the model and the test."""
