# The person takes 40 s to do their work (unless acknowledged sooner).
delays: {default: 50ms, effects: {worker.place: 40s}}
