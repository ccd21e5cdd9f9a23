"""The plugin contracts (task, frame, criterion) and the relative-kinematics algebra."""
