# monitor: filled in by the distributed-twin issue
