# nasra server: an MLflow tracking server that every run of a sweep logs to (logger.tracking_uri=http://host:port).
defaults:
  - nasra_schema
  - _self_
  - hydra: default
  - cell: default
  - robot: ur5e
  - gripper: jamming
  - objects/seen@objects
  - randomization: default
  - noise: gaussian
  - perturbation: pushes
  - reward: eq1
  - perception: state
  - controller: hold
  - logger: mlflow
  - experiment: null
  - debug: null
seed: 0
server:
  host: 127.0.0.1             # loopback only; 0.0.0.0 listens on every interface (no authentication: trusted networks only)
  port: 5000
  backend_store_uri: null     # null: sqlite:///runs/tracking/mlflow.db; or postgresql://user:password@host:5432/db (pip install 'nasra[postgres]')
  artifacts_destination: null # null: runs/tracking/mlartifacts (served through the server: clients need no shared disk); or s3://bucket/path
  workers: 2                  # server worker processes
  allowed_hosts: null         # MLflow --allowed-hosts, e.g. mlflow.lab.example,10.0.0.5:5000 (when clients use a name or public IP)
