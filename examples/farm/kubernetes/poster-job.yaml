# One huge frame as an indexed Job: 16 pods each draw their share of frame 48's points into a
# histogram part on the shared volume (`--points-shard auto --shards 16`, with
# JOB_COMPLETION_INDEX); then the merge Job below, after
#   kubectl wait --for=condition=complete job/nimbus-poster-parts --timeout=12h
# writes the PNG, the same bytes one machine's `render --frame 48` would.
apiVersion: batch/v1
kind: Job
metadata:
  name: nimbus-poster-parts
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  # A failed pod is retried; a part is written atomically, so a retry replaces it whole.
  backoffLimit: 16
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: part
          image: registry.example/nimbus:latest
          command: ["nimbus", "render", "/scene/stratus.ron", "--frame", "48",
                    "--size", "16384x4096", "--iterations", "1e11",
                    "--points-shard", "auto", "--shards", "16", "-o", "/frames/parts",
                    "--threads", "4"]
          resources:
            requests: { cpu: "4", memory: 4Gi }
          volumeMounts:
            - { name: scene, mountPath: /scene, readOnly: true }
            - { name: frames, mountPath: /frames }
      volumes:
        - name: scene
          configMap: { name: nimbus-scene }
        - name: frames
          persistentVolumeClaim: { claimName: nimbus-frames }
---
apiVersion: batch/v1
kind: Job
metadata:
  name: nimbus-poster-merge
spec:
  backoffLimit: 1
  # Created suspended; after the wait above, start it with
  #   kubectl patch job nimbus-poster-merge --type=merge -p '{"spec":{"suspend":false}}'
  suspend: true
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example/nimbus:latest
          command: ["nimbus", "merge", "/frames/parts", "-o", "/frames/stratus-poster.png"]
          resources:
            requests: { memory: 8Gi }
          volumeMounts:
            - { name: frames, mountPath: /frames }
      volumes:
        - name: frames
          persistentVolumeClaim: { claimName: nimbus-frames }
