"""The robot: the sagittal Pinocchio model, its compiled dynamics, motors, electrical side and routes."""
