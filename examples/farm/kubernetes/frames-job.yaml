# An animation as a Kubernetes indexed Job: 8 pods, each rendering its block of the frames into
# a shared volume. Kubernetes gives each pod JOB_COMPLETION_INDEX (0..7) but not the number of
# completions, so `--shard auto` takes N from `--shards 8`: keep it equal to `completions`.
#
#   kubectl create configmap nimbus-scene --from-file=stratus.ron=scenes/stratus.ron
#   kubectl apply -f volume.yaml -f frames-job.yaml
#   kubectl wait --for=condition=complete job/nimbus-frames --timeout=6h
#   kubectl apply -f assemble-job.yaml
#
# The image is yours to build: any image with the nimbus binary on PATH.
apiVersion: batch/v1
kind: Job
metadata:
  name: nimbus-frames
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  # A pod that fails (a preempted node) is retried; its frames are rewritten whole.
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: registry.example/nimbus:latest
          command: ["nimbus", "render", "/scene/stratus.ron", "-o", "/frames",
                    "--shard", "auto", "--shards", "8", "--threads", "2"]
          resources:
            requests: { cpu: "2", memory: 2Gi }
            limits: { memory: 4Gi }
          volumeMounts:
            - { name: scene, mountPath: /scene, readOnly: true }
            - { name: frames, mountPath: /frames }
      volumes:
        - name: scene
          configMap: { name: nimbus-scene }
        - name: frames
          persistentVolumeClaim: { claimName: nimbus-frames }
