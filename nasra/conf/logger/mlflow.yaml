tracking_uri: null   # null: embedded sqlite store runs/mlflow.db; or http://127.0.0.1:5000, sqlite:///path.db
experiment: nasra
