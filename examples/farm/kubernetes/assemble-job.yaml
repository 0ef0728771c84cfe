# The follow-up Job: once `kubectl wait --for=condition=complete job/nimbus-frames` returns, the
# GIF from every pod's frames (assemble refuses a directory with a frame missing). Kubernetes
# has no dependency between Jobs, hence the wait (or a workflow engine such as Argo).
apiVersion: batch/v1
kind: Job
metadata:
  name: nimbus-assemble
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: assemble
          image: registry.example/nimbus:latest
          command: ["nimbus", "assemble", "/frames", "-o", "/frames/stratus.gif"]
          volumeMounts:
            - { name: frames, mountPath: /frames }
      volumes:
        - name: frames
          persistentVolumeClaim: { claimName: nimbus-frames }
