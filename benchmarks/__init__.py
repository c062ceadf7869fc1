"""posekit side by side with peer libraries; run ``python -m benchmarks``."""
