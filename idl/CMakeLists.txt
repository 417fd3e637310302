# idl: filled in by the distributed-twin issue
