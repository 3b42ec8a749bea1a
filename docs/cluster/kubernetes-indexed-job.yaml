# One ffpick campaign split into N shards as a Kubernetes Indexed Job (batch/v1, completionMode
# Indexed): pod K runs `ffpick campaign --shard K/N` into its own record on a shared volume; when
# every pod has succeeded, merge them (see docs/cluster.md). ffpick is one static-enough binary
# with its profiles: no container build is needed beyond an image that holds a glibc (debian:12).
#
#   kubectl create configmap ffpick-bin --from-file=ffpick=target/release/ffpick
#   kubectl apply -f docs/cluster/kubernetes-indexed-job.yaml
#   kubectl wait --for=condition=complete job/ffpick-m6-campaign --timeout=2h
#   # then, from a pod or host that mounts the same volume:
#   ffpick campaign merge /records/m6/shard-* --out /records/m6/merged
apiVersion: batch/v1
kind: Job
metadata:
  name: ffpick-m6-campaign
spec:
  completionMode: Indexed
  completions: 8          # N: the number of shards
  parallelism: 8          # how many run at once
  backoffLimit: 16        # a failed pod is retried; its shard resumes where it stopped
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: ffpick
          image: debian:12-slim
          workingDir: /work
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -e
              N=8
              OUT=/records/m6/shard-$JOB_COMPLETION_INDEX
              if [ -f "$OUT/manifest.json" ]; then
                exec /opt/ffpick/ffpick campaign --resume "$OUT"
              fi
              exec /opt/ffpick/ffpick campaign --profile profiles/m6-sim.toml \
                --trials 200 --seed 6007 --no-estimation \
                --shard "$JOB_COMPLETION_INDEX/$N" --out "$OUT"
          resources:
            requests: { cpu: "1", memory: 256Mi }
            limits: { cpu: "1", memory: 512Mi }
          volumeMounts:
            - { name: bin, mountPath: /opt/ffpick }
            - { name: work, mountPath: /work }
            - { name: records, mountPath: /records }
      volumes:
        - name: bin
          configMap: { name: ffpick-bin, defaultMode: 0755 }
        # The checkout's profiles/ and recordings/models/ (for estimation campaigns).
        - name: work
          persistentVolumeClaim: { claimName: ffpick-work }
        - name: records
          persistentVolumeClaim: { claimName: ffpick-records }
