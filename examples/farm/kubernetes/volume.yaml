# The volume every pod of the render Job writes its frames to, and the follow-up Job reads:
# ReadWriteMany, so pods on different nodes mount it at once (NFS, CephFS, a cloud file store).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: nimbus-frames
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 20Gi
